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

struct EigenTermOptions {
  Reduction reduction = Reduction::kSum;
  /// Samples whose eigenvalues lie closer together than
  /// defect_tol * (1 + max |eig|) are left out: the eigenvalue gradient goes
  /// through the inverse eigenvector matrix and blows up on (nearly) defective A.
  /// A negative value picks 1e-3 for float32 and 1e-6 for float64 (about the
  /// square root of machine precision, the splitting of a defective pair).
  double defect_tol = -1.0;
};

struct EigenTerm {
  torch::Tensor value;              ///< scalar, differentiable with respect to A
  int64_t positive_eigs = 0;        ///< eigenvalues with Re > 0, over the batch
  int64_t unstable_samples = 0;     ///< samples with at least one such eigenvalue
  int64_t skipped_nonfinite = 0;    ///< samples whose A has NaN or inf entries
  int64_t skipped_defective = 0;    ///< samples with stable and unstable eigenvalues, two of
                                    /// them nearly coincident
  /// Filled during backward: samples whose gradient came out non-finite and was
  /// replaced by zero (a last line of defence behind the two filters above).
  std::shared_ptr<int64_t> zeroed_gradients = std::make_shared<int64_t>(0);
};

/// grad [B, n, n]: samples with a non-finite entry become zero and are added
/// to *zeroed. The backward hook of eigen_term, exposed for tests.
torch::Tensor zero_nonfinite_samples(const torch::Tensor& grad, int64_t* zeroed);

/// a [B, n, n]. Only the unstable samples contribute to the value and the
/// gradient (ReLU is zero elsewhere). Of those, samples with every eigenvalue
/// unstable contribute tr(A) (the sum of all eigenvalues, exactly); the rest go
/// through the differentiable torch::linalg::eigvals.
EigenTerm eigen_term(const torch::Tensor& a, const EigenTermOptions& options = {});

}  // namespace stablebc::loss
