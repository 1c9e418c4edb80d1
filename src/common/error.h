#pragma once
/// \file
/// The toolkit's errors, one small hierarchy under stablebc::Error. Every
/// message names the file, line, column or value at fault, so `main` prints it
/// as one line:
///
///     Error
///     |- InputError         bad input: a file, a flag, a config value, data given to the API
///     |  `- UsageError      a bad command-line argument (exit code 2)
///     |- TrainingDiverged   a loss became NaN or infinite (policy, autoencoder, dynamics model)
///     `- InternalError      a broken invariant inside the toolkit: a bug, please report it
///
/// Tensor preconditions inside the loss and the models stay LibTorch's
/// TORCH_CHECK (c10::Error), as LibTorch code expects.
#include <exception>
#include <stdexcept>
#include <string>

namespace stablebc {

/// The base of the toolkit's errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A problem with user input (a file, a flag, a config value, data passed to
/// the library). The CLI turns it into one line on stderr and a non-zero exit code.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A bad command-line argument (unparseable value, impossible combination of
/// flags): the CLI exits with code 2, as for any usage error.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

/// Training stopped because a loss became NaN or infinite; names the epoch,
/// step and terms.
class TrainingDiverged : public Error {
 public:
  using Error::Error;
};

/// A broken invariant inside the toolkit (e.g. stepping a finished flight):
/// a bug, not a problem with the input.
class InternalError : public Error {
 public:
  using Error::Error;
};

/// `where` is a file name; line and column are 1-based, 0 means "not known".
[[noreturn]] void throw_input_error(const std::string& where, int line, int column,
                                    const std::string& what);

/// The message of `e` as one line, as the CLI prints it: a LibTorch error's
/// without its C++ stack trace, and of any message its first line.
std::string one_line_message(const std::exception& e);

}  // namespace stablebc
