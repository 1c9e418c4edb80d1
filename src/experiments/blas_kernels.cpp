#include "stablebc/experiments/blas_kernels.h"

#include <dlfcn.h>

namespace stablebc::experiments {

std::string blas_kernels() {
  // Looked up at run time: the BLAS is whatever libblas.so.3 the system's
  // alternatives point to, which may not be OpenBLAS at all.
  using Text = char* (*)();
  const auto config = reinterpret_cast<Text>(dlsym(RTLD_DEFAULT, "openblas_get_config"));
  const auto core = reinterpret_cast<Text>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (config == nullptr) return "not OpenBLAS";
  std::string s = config();
  while (!s.empty() && s.back() == ' ') s.pop_back();
  if (core != nullptr) s += std::string(", core ") + core();
  return s;
}

}  // namespace stablebc::experiments
