#pragma once
/// \file
/// Local stability of a policy on data (paper Section III): for every row, the
/// eigenvalues of A1 = df/dx + df/du dpi/dx and the norm of A2 = df/du dpi/dy,
/// under both criteria: continuous (Re eig(A1) < 0) and discrete (the
/// one-step map I + dt A1 of a system stepped every dt has spectral radius < 1).
#include <string>
#include <vector>

#include "stablebc/datasets/dataset.h"
#include "stablebc/dynamics/dynamics.h"
#include "stablebc/loss/closed_loop_jacobian.h"

namespace stablebc::training {

struct Quantiles {
  double min = 0, p10 = 0, p50 = 0, p90 = 0, max = 0, mean = 0;
};

struct StabilityReport {
  int64_t rows = 0;
  double stable_fraction = 0;    ///< rows where every eigenvalue of A1 has Re < 0
  Quantiles max_real_eig;        ///< of max_i Re eig_i(A1) over rows
  double dt = 1.0;               ///< the control step of the discrete criterion
  double discrete_stable_fraction = 0;  ///< rows where every |eig(I + dt A1)| < 1
  Quantiles spectral_radius;     ///< of max_i |eig_i(I + dt A1)| over rows
  Quantiles a2_norm;             ///< of ||A2||_F over rows (zeros when ny = 0)
  /// What the Stable-BC term (continuous criterion) would do with these rows'
  /// A1: decided by a certificate without eigenvalues, or sent to the
  /// differentiable torch::linalg::eigvals (the rest: eigenvalues without
  /// gradient, in closed form for 2 x 2, else a Schur form).
  int64_t certified_rows = 0, eigvals_rows = 0;
};

StabilityReport stability_report(const loss::PolicyFn& policy, const dynamics::Dynamics& dyn,
                                 const datasets::Dataset& data, double dt = 1.0);

std::string report_table(const StabilityReport& report);
std::string report_json(const StabilityReport& report);

}  // namespace stablebc::training
