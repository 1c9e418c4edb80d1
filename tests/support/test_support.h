#pragma once
// Shared test helpers: temporary folders, tolerance checks that report the
// largest error, and a seeding fixture.
#include <gtest/gtest.h>
#include <torch/types.h>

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
