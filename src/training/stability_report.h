#pragma once
/// \file
/// Local stability of a policy on data (paper Section III): for every row, the
/// eigenvalues of A1 = df/dx + df/du dpi/dx and the norm of A2 = df/du dpi/dy.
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
  Quantiles a2_norm;             ///< of ||A2||_F over rows (zeros when ny = 0)
};

StabilityReport stability_report(const loss::PolicyFn& policy, const dynamics::Dynamics& dyn,
                                 const datasets::Dataset& data);

std::string report_table(const StabilityReport& report);
std::string report_json(const StabilityReport& report);

}  // namespace stablebc::training
