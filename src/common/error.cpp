#include "stablebc/common/error.h"

namespace stablebc {

void throw_input_error(const std::string& where, int line, int column,
                       const std::string& what) {
  std::string msg = where;
  if (line > 0) msg += ":" + std::to_string(line);
  if (column > 0) msg += ": column " + std::to_string(column);
  msg += ": " + what;
  throw InputError(msg);
}

}  // namespace stablebc
