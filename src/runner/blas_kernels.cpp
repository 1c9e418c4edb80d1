#include "stablebc/runner/blas_kernels.h"

#include <dlfcn.h>

namespace stablebc::experiments {

namespace {

std::string look_up() {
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

}  // namespace

std::string blas_kernels() {
  // Once per process: openblas_get_config rebuilds one static buffer at every
  // call, so two reproduce jobs asking at once could read it half written.
  static const std::string kernels = look_up();
  return kernels;
}

}  // namespace stablebc::experiments
