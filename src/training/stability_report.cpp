#include "stablebc/training/stability_report.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "stablebc/loss/eigen_term.h"

namespace stablebc::training {
namespace {

Quantiles quantiles(const torch::Tensor& values) {
  auto v = values.to(torch::kFloat64).contiguous();
  std::vector<double> s(v.data_ptr<double>(), v.data_ptr<double>() + v.numel());
  std::sort(s.begin(), s.end());
  auto at = [&](double q) {  // linear interpolation between order statistics
    const double pos = q * static_cast<double>(s.size() - 1);
    const auto lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, s.size() - 1);
    return s[lo] + (pos - static_cast<double>(lo)) * (s[hi] - s[lo]);
  };
  Quantiles q;
  q.min = s.front();
  q.p10 = at(0.1);
  q.p50 = at(0.5);
  q.p90 = at(0.9);
  q.max = s.back();
  q.mean = v.mean().item<double>();
  return q;
}

nlohmann::json to_json(const Quantiles& q) {
  return {{"min", q.min}, {"p10", q.p10}, {"p50", q.p50}, {"p90", q.p90}, {"max", q.max}, {"mean", q.mean}};
}

}  // namespace

StabilityReport stability_report(const loss::PolicyFn& policy, const dynamics::Dynamics& dyn,
                                 const datasets::Dataset& data, double dt) {
  TORCH_CHECK(data.size() > 0, "stability_report: no rows");
  TORCH_CHECK(dt > 0 && std::isfinite(dt), "stability_report: dt must be positive, got ", dt);
  const int64_t nx = data.nx(), ny = data.ny();
  // In double precision throughout: an exported policy answers in float32,
  // which model-based dynamics (the quadrotor's) would not mix with double states.
  const loss::PolicyFn in_double = [&policy](const torch::Tensor& s) { return policy(s).to(torch::kFloat64); };
  auto closed = loss::closed_loop_jacobian(in_double, dyn, data.state().to(torch::kFloat64), nx,
                                           /*include_environment=*/false, /*create_graph=*/false);
  torch::NoGradGuard no_grad;
  auto j = closed.jacobian.to(torch::kFloat64);
  auto a1 = j.narrow(2, 0, nx);
  auto max_re = torch::real(torch::linalg::eigvals(a1)).amax(-1);
  auto radius = torch::abs(torch::linalg::eigvals(torch::eye(nx, a1.options()) + dt * a1)).amax(-1);
  auto a2 = ny > 0 ? torch::linalg::matrix_norm(j.narrow(2, nx, ny), "fro", {-2, -1},
                                                /*keepdim=*/false, c10::nullopt)
                   : torch::zeros({data.size()}, torch::kFloat64);
  StabilityReport r;
  r.rows = data.size();
  r.stable_fraction = (max_re < 0).to(torch::kFloat64).mean().item<double>();
  r.max_real_eig = quantiles(max_re);
  r.dt = dt;
  r.discrete_stable_fraction = (radius < 1).to(torch::kFloat64).mean().item<double>();
  r.spectral_radius = quantiles(radius);
  r.a2_norm = quantiles(a2);
  const auto term = loss::eigen_term(a1);
  r.certified_rows = term.certified_samples;
  r.eigvals_rows = term.eigvals_samples;
  return r;
}

std::string report_table(const StabilityReport& r) {
  std::string t = fmt::format("rows: {}\nlocally stable rows, continuous (all Re eig(A1) < 0): {:.1f}%\n"
                              "locally stable rows, discrete (all |eig(I + {:g} A1)| < 1): {:.1f}%\n\n",
                              r.rows, 100.0 * r.stable_fraction, r.dt, 100.0 * r.discrete_stable_fraction);
  t += fmt::format("the Stable-BC term on these rows: {} decided by a certificate, {} by eigenvalues without gradient "
                   "(closed form or Schur), {} through eigvals (differentiated)\n\n",
                   r.certified_rows, r.rows - r.certified_rows - r.eigvals_rows, r.eigvals_rows);
  t += fmt::format("{:<18} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "quantity", "min", "p10",
                   "median", "p90", "max", "mean");
  auto row = [&](const char* name, const Quantiles& q) {
    t += fmt::format("{:<18} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g} {:>10.4g}\n", name,
                     q.min, q.p10, q.p50, q.p90, q.max, q.mean);
  };
  row("max Re eig(A1)", r.max_real_eig);
  row("max |eig(I+dt A1)|", r.spectral_radius);
  row("||A2||_F", r.a2_norm);
  return t;
}

std::string report_json(const StabilityReport& r) {
  nlohmann::json j = {{"rows", r.rows},
                      {"stable_fraction", r.stable_fraction},
                      {"max_real_eig_a1", to_json(r.max_real_eig)},
                      {"dt", r.dt},
                      {"discrete_stable_fraction", r.discrete_stable_fraction},
                      {"spectral_radius_one_step", to_json(r.spectral_radius)},
                      {"a2_frobenius_norm", to_json(r.a2_norm)},
                      {"stable_bc_term", {{"certified_rows", r.certified_rows}, {"eigvals_rows", r.eigvals_rows}}}};
  return j.dump(2) + "\n";
}

}  // namespace stablebc::training
