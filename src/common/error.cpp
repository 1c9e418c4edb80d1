#include "stablebc/common/error.h"

#include <c10/util/Exception.h>

namespace stablebc {

void throw_input_error(const std::string& where, int line, int column,
                       const std::string& what) {
  std::string msg = where;
  if (line > 0) msg += ":" + std::to_string(line);
  if (column > 0) msg += ": column " + std::to_string(column);
  msg += ": " + what;
  throw InputError(msg);
}

std::string one_line_message(const std::exception& e) {
  const auto* torch_error = dynamic_cast<const c10::Error*>(&e);
  const std::string s = torch_error ? torch_error->what_without_backtrace() : e.what();
  const auto b = s.find_first_not_of(" \n");
  if (b == std::string::npos) return s;
  return s.substr(b, s.find('\n', b) - b);
}

}  // namespace stablebc
