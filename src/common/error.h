#pragma once
/// \file
/// Errors for everything that is not a tensor precondition: the message names
/// the file, line, column or value at fault, so `main` can print it as one line.
#include <stdexcept>
#include <string>

namespace stablebc {

/// A problem with user input (a file, a flag, a config value). The CLI turns it
/// into one line on stderr and a non-zero exit code.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad command-line argument (unparseable value, impossible combination of
/// flags): the CLI exits with code 2, as for any usage error.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

/// `where` is a file name; line and column are 1-based, 0 means "not known".
[[noreturn]] void throw_input_error(const std::string& where, int line, int column,
                                    const std::string& what);

}  // namespace stablebc
