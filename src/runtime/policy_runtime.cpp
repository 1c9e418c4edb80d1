#include "stablebc/runtime/policy_runtime.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace stablebc::runtime {
namespace {

// File layout, version 1 (all little-endian):
//   "SBCRUNTM" u32 version
//   u32 nx ny nu activation, u32 n_encoder, f32 pixel_scale, encoder layers
//   vec input_mean, input_std, output_scale, output_offset
//   u32 n_layers, layers; str task, algorithm
//   u32 CRC-32 (zlib's polynomial) of everything before it
// layer: u32 out, in, f32 weight[out * in], f32 bias[out]; vec: u32 n, f32[n]; str: u32 n, bytes
constexpr char kMagic[8] = {'S', 'B', 'C', 'R', 'U', 'N', 'T', 'M'};
constexpr uint32_t kVersion = 1;
constexpr uint64_t kMaxValues = uint64_t{1} << 28;  // 1 GB of float32: no policy is larger

uint32_t crc32(const unsigned char* p, size_t n) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

class Writer {
 public:
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void vec(const std::vector<float>& v) {
    u32(static_cast<uint32_t>(v.size()));
    for (float x : v) f32(x);
  }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes_ += s;
  }
  void layer(const PolicyWeights::Layer& l) {
    u32(static_cast<uint32_t>(l.out));
    u32(static_cast<uint32_t>(l.in));
    for (float x : l.weight) f32(x);
    for (float x : l.bias) f32(x);
  }
  void raw(const char* p, size_t n) { bytes_.append(p, n); }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : b_(bytes), path_(path) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw LoadError(path_ + ": " + what + " (at byte " + std::to_string(at_) + ")");
  }
  uint32_t u32() {
    if (at_ + 4 > end_) fail("truncated");
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(b_[at_ + i])) << (8 * i);
    at_ += 4;
    return v;
  }
  float f32() {
    const uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    if (!std::isfinite(v)) fail("a weight is not finite");
    return v;
  }
  uint32_t count(uint64_t at_most, const char* what) {
    const uint32_t n = u32();
    if (n > at_most) fail(std::string(what) + " of " + std::to_string(n) + " is absurd");
    return n;
  }
  std::vector<float> vec(const char* what) {
    std::vector<float> v(count(kMaxValues, what));
    for (auto& x : v) x = f32();
    return v;
  }
  std::string str() {
    const uint32_t n = count(4096, "a name");
    if (at_ + n > end_) fail("truncated");
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  PolicyWeights::Layer layer() {
    PolicyWeights::Layer l;
    l.out = count(1u << 20, "a layer width");
    l.in = count(1u << 20, "a layer width");
    if (l.out == 0 || l.in == 0 || static_cast<uint64_t>(l.out) * static_cast<uint64_t>(l.in) > kMaxValues)
      fail("a layer of " + std::to_string(l.out) + " x " + std::to_string(l.in));
    if (at_ + 4 * static_cast<uint64_t>(l.out) * (static_cast<uint64_t>(l.in) + 1) > end_) fail("truncated");
    l.weight.resize(static_cast<size_t>(l.out * l.in));
    for (auto& x : l.weight) x = f32();
    l.bias.resize(static_cast<size_t>(l.out));
    for (auto& x : l.bias) x = f32();
    return l;
  }
  void expect_magic() {
    if (b_.size() < sizeof(kMagic) + 8 || std::memcmp(b_.data(), kMagic, sizeof(kMagic)) != 0)
      throw LoadError(path_ + ": not a stablebc runtime weights file (stablebc export --format runtime writes one)");
    end_ = b_.size() - 4;
    at_ = sizeof(kMagic);
    const unsigned char* p = reinterpret_cast<const unsigned char*>(b_.data());
    uint32_t stored = 0;
    for (int i = 0; i < 4; ++i) stored |= static_cast<uint32_t>(p[end_ + i]) << (8 * i);
    if (crc32(p, end_) != stored) throw LoadError(path_ + ": damaged (its CRC-32 does not match its contents)");
    const uint32_t version = u32();
    if (version != kVersion)
      throw LoadError(path_ + ": weights format version " + std::to_string(version) + "; this runtime reads " +
                      std::to_string(kVersion));
  }
  bool at_end() const { return at_ == end_; }

 private:
  const std::string& b_;
  const std::string& path_;
  size_t at_ = 0, end_ = 0;
};

void check_chain(const std::vector<PolicyWeights::Layer>& layers, int64_t in, const std::string& path,
                 const char* what) {
  for (const auto& l : layers) {
    if (l.in != in)
      throw LoadError(path + ": the " + what + " layers do not chain (" + std::to_string(l.in) + " inputs after " +
                      std::to_string(in) + " outputs)");
    in = l.out;
  }
}

}  // namespace

void save_weights(const PolicyWeights& w, const std::string& path) {
  Writer out;
  out.raw(kMagic, sizeof(kMagic));
  out.u32(kVersion);
  out.u32(static_cast<uint32_t>(w.nx));
  out.u32(static_cast<uint32_t>(w.ny));
  out.u32(static_cast<uint32_t>(w.nu));
  out.u32(static_cast<uint32_t>(w.activation));
  out.u32(static_cast<uint32_t>(w.encoder.size()));
  out.f32(w.pixel_scale);
  for (const auto& l : w.encoder) out.layer(l);
  out.vec(w.input_mean);
  out.vec(w.input_std);
  out.vec(w.output_scale);
  out.vec(w.output_offset);
  out.u32(static_cast<uint32_t>(w.layers.size()));
  for (const auto& l : w.layers) out.layer(l);
  out.str(w.task);
  out.str(w.algorithm);
  const auto& b = out.bytes();
  out.u32(crc32(reinterpret_cast<const unsigned char*>(b.data()), b.size()));
  // Beside the target, then renamed: a failed write never leaves half a file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(out.bytes().data(), static_cast<std::streamsize>(out.bytes().size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw LoadError(path + ": cannot write the weights file");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw LoadError(path + ": cannot write the weights file");
  }
}

PolicyWeights load_weights(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path + ": weights file not found or unreadable");
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  Reader r(bytes, path);
  r.expect_magic();
  PolicyWeights w;
  w.nx = r.count(1u << 20, "nx");
  w.ny = r.count(1u << 24, "ny");
  w.nu = r.count(1u << 20, "nu");
  const uint32_t act = r.u32();
  if (act > 1) r.fail("unknown activation " + std::to_string(act));
  w.activation = static_cast<Activation>(act);
  const uint32_t n_encoder = r.count(64, "the encoder's layer count");
  w.pixel_scale = r.f32();
  for (uint32_t i = 0; i < n_encoder; ++i) w.encoder.push_back(r.layer());
  w.input_mean = r.vec("input_mean");
  w.input_std = r.vec("input_std");
  w.output_scale = r.vec("output_scale");
  w.output_offset = r.vec("output_offset");
  const uint32_t n_layers = r.count(1000, "the layer count");
  for (uint32_t i = 0; i < n_layers; ++i) w.layers.push_back(r.layer());
  w.task = r.str();
  w.algorithm = r.str();
  if (!r.at_end()) r.fail("bytes after the weights");
  if (w.nx + w.ny == 0 || w.nu == 0 || w.layers.empty()) throw LoadError(path + ": a policy without inputs or layers");
  if (!(w.pixel_scale > 0)) throw LoadError(path + ": the pixel scale must be positive");
  const int64_t code = w.encoder.empty() ? w.ny : w.encoder.back().out;
  if (!w.encoder.empty()) check_chain(w.encoder, w.ny, path, "encoder");
  check_chain(w.layers, w.nx + code, path, "policy");
  if (w.layers.back().out != w.nu) throw LoadError(path + ": the last layer's width is not nu");
  const auto n = static_cast<size_t>(w.nx + code);
  if (w.input_mean.size() != n || w.input_std.size() != n || w.output_scale.size() != static_cast<size_t>(w.nu) ||
      w.output_offset.size() != static_cast<size_t>(w.nu))
    throw LoadError(path + ": the normalisation or the output map has the wrong size");
  for (float s : w.input_std)
    if (!(s > 0)) throw LoadError(path + ": an input_std is not positive");
  return w;
}

// ---- the runtime -----------------------------------------------------------------

template <class Scalar>
PolicyRuntime<Scalar>::PolicyRuntime(const PolicyWeights& w)
    : nx_(w.nx), ny_(w.ny), nu_(w.nu), tanh_(w.activation == Activation::kTanh),
      pixel_scale_(static_cast<Scalar>(w.pixel_scale)), task_(w.task), algorithm_(w.algorithm) {
  int64_t widest = nx_ + ny_;
  auto dense = [&widest](const PolicyWeights::Layer& l) {
    Dense d;
    d.weight = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                   l.weight.data(), l.out, l.in)
                   .template cast<Scalar>();
    d.bias = Eigen::Map<const Eigen::VectorXf>(l.bias.data(), l.out).template cast<Scalar>();
    widest = std::max({widest, l.out, l.in});
    return d;
  };
  for (const auto& l : w.encoder) encoder_.push_back(dense(l));
  for (const auto& l : w.layers) layers_.push_back(dense(l));
  code_ = w.encoder.empty() ? ny_ : w.encoder.back().out;
  auto vec = [](const std::vector<float>& v) {
    return Eigen::Map<const Eigen::VectorXf>(v.data(), static_cast<Eigen::Index>(v.size())).template cast<Scalar>();
  };
  mean_ = vec(w.input_mean);
  std_dev_ = vec(w.input_std);  // divided by in act(), as the exported module does
  out_scale_ = vec(w.output_scale);
  out_offset_ = vec(w.output_offset);
  a_ = Vector::Zero(widest + 1);
  b_ = Vector::Zero(widest + 1);
}

template <class Scalar>
void PolicyRuntime<Scalar>::layer(const Dense& d, const Vector& from, Vector& to, bool relu, bool tanh) noexcept {
  const auto out = d.weight.rows(), in = d.weight.cols();
  auto y = to.head(out);
  y.noalias() = d.weight * from.head(in);
  y += d.bias;
  if (relu) y = y.cwiseMax(Scalar(0));
  if (tanh) y = y.array().tanh().matrix();
}

template <class Scalar>
void PolicyRuntime<Scalar>::act(const Scalar* state, Scalar* action) noexcept {
  const Eigen::Map<const Vector> s(state, nx_ + ny_);
  Vector* from = &a_;
  Vector* to = &b_;
  if (!encoder_.empty()) {
    // (x, pixels) -> (x, E(pixels)): the code goes behind x in `to`, built in `from`.
    from->head(ny_) = s.tail(ny_) / pixel_scale_;
    for (size_t i = 0; i < encoder_.size(); ++i) {
      layer(encoder_[i], *from, *to, i + 1 < encoder_.size(), false);
      std::swap(from, to);
    }
    // `from` holds the code; put x in front of it in `to`.
    to->head(nx_) = s.head(nx_);
    to->segment(nx_, code_) = from->head(code_);
    std::swap(from, to);
  } else {
    from->head(nx_ + ny_) = s;
  }
  const auto n = nx_ + code_;
  from->head(n) = (from->head(n) - mean_).cwiseQuotient(std_dev_);
  for (size_t i = 0; i < layers_.size(); ++i) {
    const bool hidden = i + 1 < layers_.size();
    layer(layers_[i], *from, *to, hidden && !tanh_, hidden && tanh_);
    std::swap(from, to);
  }
  Eigen::Map<Vector>(action, nu_) = from->head(nu_).cwiseProduct(out_scale_) + out_offset_;
}

template class PolicyRuntime<float>;
template class PolicyRuntime<double>;

}  // namespace stablebc::runtime
