#pragma once
/// \file
/// The stability term of Stable-BC (paper Eq. 7 and 11): sum_i ReLU(Re eig_i(A))
/// over a batch of error-dynamics matrices, differentiated through
/// torch::linalg::eigvals, with a guard that keeps NaN away from the weights.
#include <torch/types.h>

#include <cstdint>
#include <memory>

namespace stablebc::loss {

enum class Reduction { kSum, kMean };  ///< over the batch; the reference sums

/// What "stable" means for the closed loop's error dynamics A.
enum class Stability {
  kContinuous,  ///< the paper's: every Re eig(A) < 0, penalised by ReLU(Re eig)
  /// For a system stepped as x(t+1) = x(t) + dt x_dot: every eigenvalue mu of
  /// the one-step map M = I + dt A inside the circle of radius 1 - margin,
  /// penalised by ReLU(|mu| - (1 - margin)).
  kDiscrete,
};

struct EigenTermOptions {
  Reduction reduction = Reduction::kSum;
  /// Samples whose eigenvalues lie closer together than
  /// defect_tol * (1 + max |eig|) are left out: the eigenvalue gradient goes
  /// through the inverse eigenvector matrix and blows up on (nearly) defective A.
  /// A negative value picks 1e-3 for float32 and 1e-6 for float64 (about the
  /// square root of machine precision, the splitting of a defective pair).
  double defect_tol = -1.0;
  Stability stability = Stability::kContinuous;
  double dt = 1.0;      ///< discrete only: the control step of the system the policy runs in
  double margin = 0.0;  ///< discrete only: in [0, 1); the radius penalised beyond is 1 - margin
};

struct EigenTerm {
  torch::Tensor value;              ///< scalar, differentiable with respect to A
  int64_t positive_eigs = 0;        ///< unstable eigenvalues over the batch (Re > 0; discrete: |mu| > 1 - margin)
  int64_t unstable_samples = 0;     ///< samples with at least one such eigenvalue
  int64_t skipped_nonfinite = 0;    ///< samples whose A has NaN or inf entries
  int64_t skipped_defective = 0;    ///< samples with stable and unstable eigenvalues, two of
                                    /// them nearly coincident
  /// Samples decided by a certificate (Gershgorin discs, the symmetric part's
  /// definiteness, the Routh test) without computing their eigenvalues.
  int64_t certified_samples = 0;
  /// Samples whose eigenvalues went through the differentiable
  /// torch::linalg::eigvals (those with eigenvalues on both sides).
  int64_t eigvals_samples = 0;
  /// Filled during backward: samples whose gradient came out non-finite and was
  /// replaced by zero (a last line of defence behind the two filters above).
  std::shared_ptr<int64_t> zeroed_gradients = std::make_shared<int64_t>(0);
};

/// grad [B, n, n]: samples with a non-finite entry become zero and are added
/// to *zeroed. The backward hook of eigen_term, exposed for tests.
torch::Tensor zero_nonfinite_samples(const torch::Tensor& grad, int64_t* zeroed);

/// a [B, n, n]. Only the unstable samples contribute to the value and the
/// gradient (ReLU is zero elsewhere). Continuous: each sample is first
/// screened by certificates (Gershgorin discs, the Cholesky factorisation of
/// its symmetric part, for n <= 16 the Routh test), then by a real Schur form
/// without vectors. Continuous: samples with every eigenvalue
/// unstable contribute tr(A) (the sum of all eigenvalues, exactly); the rest go
/// through the differentiable torch::linalg::eigvals. Discrete: every unstable
/// sample goes through eigvals of I + dt A, except (nearly) defective ones whose
/// eigenvalues are all real, of one sign and beyond the radius: they contribute
/// |tr(I + dt A)| - n (1 - margin), which is the sum of the |mu| exactly.
EigenTerm eigen_term(const torch::Tensor& a, const EigenTermOptions& options = {});

}  // namespace stablebc::loss
