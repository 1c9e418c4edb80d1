#pragma once
/// \file
/// A cheap certificate that a small real matrix is Hurwitz (every eigenvalue
/// has a negative real part), without computing its eigenvalues.
///
/// The Stable-BC loss only needs the eigenvalues of the matrices that have an
/// eigenvalue with a positive real part; on the quadrotor most of the 6x6
/// closed-loop matrices have none. The characteristic polynomial (Faddeev-
/// LeVerrier, one n x n product per coefficient) and its Routh array decide
/// that in about a tenth of the time of a real Schur decomposition.
#include <cstdint>

namespace stablebc::loss {

/// True when `a` (n x n, row-major) is certainly Hurwitz: every coefficient
/// of its characteristic polynomial and every entry of the Routh array's first
/// column, computed for a / max|a_ij| in double precision, exceeds four times
/// a running bound on its own rounding error (carried through the Faddeev-
/// LeVerrier products and the Routh rows), so ill-conditioned matrices are
/// never certified by accident.
/// False means "not certified" (unstable, on or near the imaginary axis, or a
/// Routh entry too small to trust): the caller then decides with eigenvalues.
/// Non-finite entries and n < 1 are never certified. n up to kMaxHurwitzOrder.
bool certainly_hurwitz(const double* a, int64_t n);

inline constexpr int64_t kMaxHurwitzOrder = 16;

}  // namespace stablebc::loss
