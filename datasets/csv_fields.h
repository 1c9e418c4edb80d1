#pragma once
/// \file
/// The pieces of a CSV line every reader of the project's CSV files shares:
/// splitting into trimmed fields (so a Windows line end or spaces around a
/// value do not matter), checked numbers and integers whose errors name the
/// file, line and column, and a field as a message may show it.
#include <cstdint>
#include <string>
#include <vector>

namespace stablebc::datasets {

/// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(const std::string& s);

/// The comma-separated fields of `line`, each trimmed; a trailing comma
/// gives a last, empty field.
std::vector<std::string> split_fields(const std::string& line);

/// A field as it appears in a message: control bytes (a NUL would end the
/// message) shown as hexadecimal escapes (a backslash, x and two digits), and
/// at most 40 characters of a long one.
std::string shown(const std::string& field);

/// InputError naming path:line:column for an empty field, one that is not a
/// number, or one that is not finite (a subnormal is a fine value).
double parse_number(const std::string& path, int line, int column, const std::string& field);

/// The same, and the number must be a whole number of at most 9e15 in size.
int64_t parse_integer(const std::string& path, int line, int column, const std::string& field);

}  // namespace stablebc::datasets
