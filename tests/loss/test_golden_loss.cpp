// The Stable-BC loss against golden values computed independently in Python
// (PyTorch, float64; shared/tools/golden_loss.py): every term and the gradient
// with respect to every weight and bias.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "stablebc/models/policy.h"
#include "stablebc/dynamics/quadrotor.h"
#include "stablebc/dynamics/single_integrator.h"
#include "stablebc/loss/stable_bc_loss.h"
#include "tests/support/test_support.h"

namespace stablebc::loss {
namespace {

using stablebc::testing::all_close;
using nlohmann::json;

torch::Tensor to_tensor(const json& j) {
  if (j.is_array() && !j.empty() && j[0].is_array()) {
    std::vector<torch::Tensor> rows;
    for (const auto& r : j) rows.push_back(to_tensor(r));
    return torch::stack(rows);
  }
  return torch::tensor(j.get<std::vector<double>>(), torch::kFloat64);
}

json load_cases() {
  std::ifstream in(std::string(STABLEBC_FIXTURES_DIR) + "/stable_bc_loss_golden.json");
  EXPECT_TRUE(in.good()) << "fixture missing in " << STABLEBC_FIXTURES_DIR;
  return json::parse(in)["cases"];
}

class GoldenLoss : public ::testing::TestWithParam<int> {};

TEST_P(GoldenLoss, TermsAndGradientsMatch) {
  const auto cases = load_cases();
  ASSERT_LT(GetParam(), static_cast<int>(cases.size()));
  const auto& c = cases[GetParam()];
  SCOPED_TRACE(c["name"].get<std::string>());
  const auto sizes = c["sizes"].get<std::vector<int64_t>>();
  const int64_t nx = c["nx"].get<int64_t>();
  const bool model_free = c["form"] == "model_free";
  std::vector<int64_t> hidden(sizes.begin() + 1, sizes.end() - 1);
  models::Policy policy(models::PolicyOptions(nx, sizes.front() - nx, sizes.back())
                            .hidden(hidden)
                            .activation(models::parse_activation(c["activation"])));
  policy->to(torch::kFloat64);
  {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < policy->layers().size(); ++i) {
      policy->layers()[i]->weight.copy_(to_tensor(c["W"][i]));
      policy->layers()[i]->bias.copy_(to_tensor(c["b"][i]));
    }
  }
  const auto offset = to_tensor(c["output_offset"]);
  policy->set_output_affine(torch::ones_like(offset), offset);

  std::unique_ptr<dynamics::Dynamics> dyn;
  if (model_free) dyn = std::make_unique<dynamics::SingleIntegrator>(nx);
  else dyn = std::make_unique<dynamics::Quadrotor>();
  StableBcLossOptions opt;
  opt.form = model_free ? LossForm::kModelFree : LossForm::kModelBased;
  opt.lambda_a2 = c["lambda_a2"].get<double>();
  opt.lambda_eig = c["lambda_eig"].get<double>();
  const PolicyFn fn = [&](const torch::Tensor& s) { return policy->forward(s); };
  auto terms = stable_bc_loss(fn, dyn.get(), to_tensor(c["s"]), to_tensor(c["u_target"]), nx, opt);

  const auto& e = c["expected"];
  constexpr double kRel = 1e-9;
  auto near = [&](const torch::Tensor& got, const char* key) {
    const double want = e[key].get<double>();
    EXPECT_NEAR(got.item<double>(), want, kRel * std::max(1.0, std::abs(want))) << key;
  };
  near(terms.mse, "mse");
  near(terms.eig, "eig_term");
  near(terms.a2, "a2_term");
  near(terms.total, "total");
  EXPECT_EQ(terms.eigen.positive_eigs, e["positive_real_eigs"].get<int64_t>());
  EXPECT_EQ(terms.eigen.skipped_defective + terms.eigen.skipped_nonfinite, 0);

  policy->zero_grad();
  terms.total.backward();
  for (size_t i = 0; i < policy->layers().size(); ++i) {
    const auto& layer = policy->layers()[i];
    const auto dw = to_tensor(e["dW"][i]), db = to_tensor(e["db"][i]);
    auto gw = layer->weight.grad().defined() ? layer->weight.grad() : torch::zeros_like(dw);
    auto gb = layer->bias.grad().defined() ? layer->bias.grad() : torch::zeros_like(db);
    EXPECT_TRUE(all_close(gw, dw, 1e-12, kRel)) << "dW[" << i << "]";
    EXPECT_TRUE(all_close(gb, db, 1e-12, kRel)) << "db[" << i << "]";
  }
}

INSTANTIATE_TEST_SUITE_P(Fixture, GoldenLoss, ::testing::Range(0, 4));

}  // namespace
}  // namespace stablebc::loss
