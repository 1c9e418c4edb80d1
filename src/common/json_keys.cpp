#include "stablebc/common/json_keys.h"

#include <nlohmann/json.hpp>

#include <set>
#include <vector>

#include "stablebc/common/error.h"

namespace stablebc {
namespace {

// Reads the text as events and stops at the first key an object already has.
class DuplicateKeys : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool repeated = false;
  std::string found;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    keys_.emplace_back();
    return true;
  }
  bool key(string_t& k) override {
    if (keys_.back().insert(k).second) return true;
    repeated = true;
    found = k;
    return false;
  }
  bool end_object() override {
    keys_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  std::vector<std::set<std::string>> keys_;  // of each object open at this point
};

}  // namespace

void refuse_duplicate_keys(const std::string& text, const std::string& source) {
  DuplicateKeys sax;
  nlohmann::json::sax_parse(text, &sax);
  if (sax.repeated) throw InputError(source + ": key '" + sax.found + "' is given twice");
}

}  // namespace stablebc
