#include "src/cli/cli_support.h"

#include <sstream>

#include "src/common/error.h"

namespace stablebc::cli {

std::vector<int64_t> parse_int_list(const std::string& text, const std::string& flag) {
  std::vector<int64_t> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v <= 0)
      throw UsageError(flag + ": expected positive integers separated by commas, got '" + text + "'");
    values.push_back(v);
  }
  if (values.empty()) throw UsageError(flag + ": expected at least one value");
  return values;
}

}  // namespace stablebc::cli
