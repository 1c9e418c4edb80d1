#pragma once
/// \file
/// Words for /bin/sh, for the commands the project writes (a record's rerun
/// command, job lists, gnuplot's call).
#include <string>

namespace stablebc {

/// `s` as one word for sh: unchanged when it is plainly safe (letters,
/// digits and _.,=+-/:@%), else in single quotes, each quote inside closed, escaped and reopened.
std::string shell_quote(const std::string& s);

}  // namespace stablebc
