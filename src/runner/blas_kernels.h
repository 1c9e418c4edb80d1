#pragma once
/// \file
/// Which BLAS, and which of its kernels, computed a result. OpenBLAS picks its
/// kernels by CPU (or by OPENBLAS_CORETYPE), and different kernels sum in a
/// different order: the same binary and seed give results that differ in the
/// last bits (on the intersection, final losses about 1 % apart after 4000
/// epochs). Run records name them so that a comparison knows what it compares.
#include <string>

namespace stablebc::experiments {

/// e.g. "OpenBLAS 0.3.21 NO_AFFINITY USE_OPENMP Haswell MAX_THREADS=64, core Haswell";
/// "not OpenBLAS" when the process's BLAS does not export openblas_get_config
/// (the reference BLAS, for one).
std::string blas_kernels();

}  // namespace stablebc::experiments
