#pragma once
// Shared test helpers: temporary folders, file readers, tolerance checks
// that report the largest error, and a seeding fixture.
#include <gtest/gtest.h>
#include <torch/types.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace stablebc::testing {

// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes `text` to `path`.
void write_file(const std::string& path, const std::string& text);

// The JSON document in `path` (the file's text: stablebc::read_text_file).
nlohmann::json read_json(const std::string& path);

// A fixture for tests that draw random numbers: each test starts with
// torch's default generator seeded with kSeed, and `gen` is a generator of
// its own with that seed, so that a test's numbers do not depend on which
// tests ran before it in the same process.
class SeededTest : public ::testing::Test {
 protected:
  static constexpr uint64_t kSeed = 0;
  void SetUp() override;
  at::Generator gen;
};

// Passes when max |a - b| <= atol + rtol * max |b|; the message gives the largest error.
::testing::AssertionResult all_close(const torch::Tensor& a, const torch::Tensor& b,
                                     double atol, double rtol = 0.0);

// Central finite-difference gradient of the scalar `fn` at `x` (float64).
torch::Tensor finite_difference_gradient(const std::function<double(const torch::Tensor&)>& fn,
                                         const torch::Tensor& x, double h = 1e-6);

// Expects `statement` to throw an exception whose message contains every `part`.
#define EXPECT_THROW_WITH(statement, exception_type, ...)                          \
  do {                                                                            \
    try {                                                                         \
      statement;                                                                  \
      ADD_FAILURE() << "expected " #exception_type " from: " #statement;          \
    } catch (const exception_type& e) {                                           \
      for (const std::string& part : std::initializer_list<std::string>{__VA_ARGS__}) \
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos)            \
            << "message '" << e.what() << "' lacks '" << part << "'";             \
    }                                                                             \
  } while (0)

}  // namespace stablebc::testing
