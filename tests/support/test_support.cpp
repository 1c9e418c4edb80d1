#include "tests/support/test_support.h"

#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "stablebc/common/atomic_file.h"
#include "stablebc/models/initialization.h"

namespace stablebc::testing {

TempDir::TempDir() {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path();
  do {
    path_ = (base / ("stablebc_test_" + std::to_string(rd()))).string();
  } while (std::filesystem::exists(path_));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text_file(path)); }

void SeededTest::SetUp() {
  torch::manual_seed(kSeed);
  gen = models::make_generator(kSeed);
}

::testing::AssertionResult all_close(const torch::Tensor& a, const torch::Tensor& b, double atol,
                                     double rtol) {
  if (a.sizes() != b.sizes())
    return ::testing::AssertionFailure() << "shapes differ: " << a.sizes() << " vs " << b.sizes();
  auto ad = a.detach().to(torch::kFloat64), bd = b.detach().to(torch::kFloat64);
  const double err = ad.numel() ? (ad - bd).abs().max().item<double>() : 0.0;
  const double scale = bd.numel() ? bd.abs().max().item<double>() : 0.0;
  const double tol = atol + rtol * scale;
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "largest error " << err << " exceeds tolerance " << tol
                                       << " (largest |expected| " << scale << ")";
}

torch::Tensor finite_difference_gradient(const std::function<double(const torch::Tensor&)>& fn,
                                         const torch::Tensor& x, double h) {
  auto base = x.detach().to(torch::kFloat64).contiguous().clone();
  auto grad = torch::zeros_like(base);
  auto flat = base.view({-1});
  auto g = grad.view({-1});
  for (int64_t i = 0; i < flat.numel(); ++i) {
    const double v = flat[i].item<double>();
    flat[i] = v + h;
    const double up = fn(base);
    flat[i] = v - h;
    const double down = fn(base);
    flat[i] = v;
    g[i] = (up - down) / (2.0 * h);
  }
  return grad;
}

}  // namespace stablebc::testing
