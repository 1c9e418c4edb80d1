#pragma once
/// \file
/// A policy for a robot's control loop without LibTorch: the exported
/// policy's arithmetic (the visual task's encoder, input normalisation, the
/// MLP, the output map) on Eigen, over a weights file that `stablebc export
/// --format runtime` writes from a policy.pt.
///
///     stablebc::runtime::PolicyRuntime<double> policy("policy.sbcw");   // allocates here ...
///     policy.act(state, action);   // ... and never again: no heap, no lock, a bounded time
///
/// `state` holds nx + ny values (x then y; the visual task's y is the raw
/// pixels), `action` receives nu. After construction act() allocates
/// nothing and takes no lock (a test counts every operator new and malloc
/// over 100,000 calls). Depends on Eigen and the C++ standard library only.
#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace stablebc::runtime {

/// A weights file that cannot be used: missing, truncated, corrupted (its
/// CRC-32), of another format or version, absurd sizes, or non-finite values.
/// The message names the file.
class LoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Activation : uint32_t { kReLU = 0, kTanh = 1 };

/// The contents of a weights file, as float32 values (the exported policy's precision).
struct PolicyWeights {
  struct Layer {
    int64_t out = 0, in = 0;
    std::vector<float> weight;  ///< [out, in], row-major
    std::vector<float> bias;    ///< [out]
  };
  int64_t nx = 0, ny = 0, nu = 0;  ///< ny: the raw input's (the pixels, with an encoder)
  Activation activation = Activation::kReLU;
  std::vector<Layer> encoder;      ///< ReLU between layers, none after the last; empty: no encoder
  float pixel_scale = 1.0f;        ///< the encoder's input is y / pixel_scale
  std::vector<float> input_mean, input_std;        ///< [nx + code]
  std::vector<float> output_scale, output_offset;  ///< [nu]
  std::vector<Layer> layers;       ///< `activation` between layers, none after the last
  std::string task, algorithm;     ///< what the policy is, as its policy.pt says
};

/// Writes `w` to `path` (format version 1, little-endian, CRC-32 at the end).
/// Throws LoadError naming the file if it cannot be written.
void save_weights(const PolicyWeights& w, const std::string& path);
/// Reads and checks a weights file.
PolicyWeights load_weights(const std::string& path);

template <class Scalar>
class PolicyRuntime {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  explicit PolicyRuntime(const std::string& path) : PolicyRuntime(load_weights(path)) {}
  explicit PolicyRuntime(const PolicyWeights& weights);

  int64_t nx() const { return nx_; }
  int64_t ny() const { return ny_; }
  int64_t nu() const { return nu_; }
  int64_t state_size() const { return nx_ + ny_; }
  const std::string& task() const { return task_; }
  const std::string& algorithm() const { return algorithm_; }

  /// state [nx + ny] -> action [nu], caller-owned memory. No allocation, no lock.
  void act(const Scalar* state, Scalar* action) noexcept;

 private:
  struct Dense {
    Matrix weight;
    Vector bias;
  };
  // One layer from the front of buffer `from` into `to`, then the activation.
  void layer(const Dense& d, const Vector& from, Vector& to, bool relu, bool tanh) noexcept;

  int64_t nx_, ny_, nu_, code_ = 0;
  bool tanh_ = false;
  Scalar pixel_scale_ = 1;
  std::vector<Dense> encoder_, layers_;
  Vector mean_, std_dev_, out_scale_, out_offset_;
  Vector a_, b_;  ///< work buffers, as wide as the widest layer
  std::string task_, algorithm_;
};

extern template class PolicyRuntime<float>;
extern template class PolicyRuntime<double>;

}  // namespace stablebc::runtime
