#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <fstream>

#include "stablebc/models/torchscript_export.h"
#include "stablebc/common/error.h"
#include "tests/support/test_support.h"

namespace stablebc::models {
namespace {

using stablebc::testing::all_close;
using stablebc::testing::TempDir;

Policy trained_looking_policy(Activation act) {
  Policy p(PolicyOptions(2, 2, 2).hidden({32, 16}).activation(act));
  p->reset_parameters(make_generator(9));
  p->set_input_normalization(torch::tensor({-5.0, 0.0, 1.0, -2.0}), torch::tensor({3.0, 6.0, 2.0, 0.5}));
  p->set_output_affine(torch::tensor({2.0, 0.5}), torch::tensor({0.1, -0.3}));
  return p;
}

TEST(TorchScriptExport, RoundTripInCppMatchesNativeModule) {
  TempDir dir;
  for (auto act : {Activation::kReLU, Activation::kTanh}) {
    auto policy = trained_looking_policy(act);
    export_policy(policy, {"stable_bc", "single_integrator", "test"}, dir.file("p.pt"));
    ExportedPolicy loaded(dir.file("p.pt"));
    EXPECT_EQ(loaded.info().nx, 2);
    EXPECT_EQ(loaded.info().ny, 2);
    EXPECT_EQ(loaded.info().nu, 2);
    EXPECT_EQ(loaded.info().algorithm, "stable_bc");
    EXPECT_EQ(loaded.info().dynamics, "single_integrator");
    auto s = torch::randn({50, 4}, make_generator(1)) * 8;
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(all_close(loaded.forward(s), policy->forward(s), 1e-6));
  }
}

TEST(TorchScriptExport, BadFilesAndShapesAreClearErrors) {
  TempDir dir;
  EXPECT_THROW_WITH(ExportedPolicy(dir.file("none.pt")), InputError, "none.pt", "not found");
  stablebc::testing::write_file(dir.file("junk.pt"), "not a zip");
  EXPECT_THROW_WITH(ExportedPolicy(dir.file("junk.pt")), InputError, "junk.pt", "not a zip archive");
  auto policy = trained_looking_policy(Activation::kReLU);
  export_policy(policy, {"bc", "single_integrator", "test"}, dir.file("p.pt"));
  ExportedPolicy loaded(dir.file("p.pt"));
  EXPECT_THROW_WITH(loaded.forward(torch::zeros({3, 5})), InputError, "expects states with 4 columns");
  EXPECT_THROW_WITH(loaded.expect_dimensions(6, 0, 3), InputError, "nx=2, ny=2, nu=2", "expected nx=6");
}

// The exported file must also load in Python (Debian's python3-torch) with the
// same outputs and readable attributes.
TEST(TorchScriptExport, LoadsInPythonWithTheSameOutputs) {
  const std::string python = STABLEBC_PYTHON;
  if (std::system((python + " -c 'import torch' >/dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << python << " with torch is not installed (scripts/setup.sh installs python3-torch)";
  TempDir dir;
  auto policy = trained_looking_policy(Activation::kTanh);
  export_policy(policy, {"stable_bc", "single_integrator", "test"}, dir.file("p.pt"));
  auto s = torch::randn({20, 4}, make_generator(2)) * 5;
  {
    std::ofstream in(dir.file("in.txt"));
    in.precision(9);
    for (int64_t i = 0; i < s.size(0); ++i)
      for (int64_t k = 0; k < 4; ++k) in << s[i][k].item<float>() << (k == 3 ? "\n" : " ");
  }
  std::ofstream(dir.file("check.py"))
      << "import sys, torch\n"
         "m = torch.jit.load(sys.argv[1])\n"
         "rows = [[float(v) for v in l.split()] for l in open(sys.argv[2])]\n"
         "out = m(torch.tensor(rows, dtype=torch.float32))\n"
         "with open(sys.argv[3], 'w') as f:\n"
         "    f.write(f'{m.nx} {m.ny} {m.nu} {m.algorithm}\\n')\n"
         "    for r in out.tolist(): f.write(' '.join(repr(v) for v in r) + '\\n')\n";
  const std::string cmd = python + " " + dir.file("check.py") + " " + dir.file("p.pt") + " " +
                          dir.file("in.txt") + " " + dir.file("out.txt");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream out(dir.file("out.txt"));
  int64_t nx, ny, nu;
  std::string alg;
  out >> nx >> ny >> nu >> alg;
  EXPECT_EQ(nx, 2);
  EXPECT_EQ(ny, 2);
  EXPECT_EQ(nu, 2);
  EXPECT_EQ(alg, "stable_bc");
  std::vector<double> values;
  double v;
  while (out >> v) values.push_back(v);
  ASSERT_EQ(values.size(), 40u);
  auto py = torch::tensor(values, torch::kFloat64).view({20, 2});
  torch::NoGradGuard no_grad;
  // Re-read the inputs exactly as Python saw them (9 significant digits).
  std::ifstream back(dir.file("in.txt"));
  std::vector<float> rows;
  float f;
  while (back >> f) rows.push_back(f);
  auto s_seen = torch::tensor(rows).view({20, 4});
  EXPECT_TRUE(all_close(py, policy->forward(s_seen), 1e-6));
}

}  // namespace
}  // namespace stablebc::models
