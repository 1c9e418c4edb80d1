#pragma once
/// \file
/// JSON objects with a key given twice: parsers keep the last value without a
/// word, so a settings file that says `"epochs"` twice is refused instead.
#include <string>

namespace stablebc {

/// InputError "SOURCE: key 'K' is given twice" if an object anywhere in the
/// JSON `text` repeats a key; text that is not JSON is left to the parser
/// that reads it next, which says what is wrong.
void refuse_duplicate_keys(const std::string& text, const std::string& source);

}  // namespace stablebc
