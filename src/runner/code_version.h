#pragma once
/// \file
/// The code a result was made with, for run records: the project's version
/// and the commit of the sources it was built from.
#include <string>

namespace stablebc::experiments {

/// e.g. "0.4.0 3f9c2a1b7d0e" ("+changes" after a hash built with uncommitted
/// edits; "unknown" for a tree without git).
std::string code_version();

}  // namespace stablebc::experiments
