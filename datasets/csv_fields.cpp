#include "stablebc/datasets/csv_fields.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "stablebc/common/error.h"

namespace stablebc::datasets {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  if (line.empty()) return fields;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

std::string shown(const std::string& field) {
  std::string out;
  size_t i = 0;
  for (; i < field.size() && out.size() < 40; ++i) {
    const auto c = static_cast<unsigned char>(field[i]);
    out += c < 0x20 || c == 0x7f ? fmt::format("\\x{:02x}", c) : std::string(1, field[i]);
  }
  if (i < field.size()) out += fmt::format("... ({} characters)", field.size());
  return out;
}

double parse_number(const std::string& path, int line, int column, const std::string& field) {
  if (field.empty()) throw_input_error(path, line, column, "empty field");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size())
    throw_input_error(path, line, column, "'" + shown(field) + "' is not a number");
  // Only overflow is an error: strtod's ERANGE also flags a subnormal such as
  // 1e-320, which is a fine value.
  if (!std::isfinite(v))
    throw_input_error(path, line, column, "value '" + shown(field) + "' is not finite");
  return v;
}

int64_t parse_integer(const std::string& path, int line, int column, const std::string& field) {
  const double v = parse_number(path, line, column, field);
  if (v != std::floor(v) || std::fabs(v) > 9.0e15)
    throw_input_error(path, line, column, "'" + shown(field) + "' is not an integer");
  return static_cast<int64_t>(v);
}

}  // namespace stablebc::datasets
