#include "stablebc/experts/mppi.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "stablebc/common/error.h"
#include "stablebc/common/seed.h"
#include "stablebc/dynamics/quadrotor_model.h"

namespace stablebc::experts {
namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;

// The generator's state expansion from one seed (splitmix64, as xoshiro's authors seed it).
uint64_t splitmix64(uint64_t& s) {
  uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Eight interleaved xoshiro128+ generators: the loop over lanes vectorises.
struct Xoshiro8 {
  uint32_t s[4][8];
  explicit Xoshiro8(uint64_t key) {
    for (int j = 0; j < 8; ++j)
      for (int w = 0; w < 4; w += 2) {
        const uint64_t v = splitmix64(key);
        s[w][j] = static_cast<uint32_t>(v);
        s[w + 1][j] = static_cast<uint32_t>(v >> 32) | 1u;  // never all zero
      }
  }
  void fill(uint32_t* out, size_t n) {  // n a multiple of 8
    for (size_t i = 0; i < n; i += 8)
      for (int j = 0; j < 8; ++j) {
        const uint32_t r = s[0][j] + s[3][j];
        const uint32_t t = s[1][j] << 9;
        s[2][j] ^= s[0][j];
        s[3][j] ^= s[1][j];
        s[1][j] ^= s[2][j];
        s[0][j] ^= s[3][j];
        s[2][j] ^= t;
        s[3][j] = (s[3][j] << 11) | (s[3][j] >> 21);
        out[i + j] = r;
      }
  }
};

// Standard normals into z[0, n) (n even) from raw bits, by Box-Muller on
// the top 24 bits of each number.
void box_muller(const uint32_t* bits, float* z, size_t n) {
  constexpr float kScale = 1.0f / 16777216.0f;
  const size_t half = n / 2;
  for (size_t i = 0; i < half; ++i) {
    z[i] = static_cast<float>(static_cast<int32_t>(bits[i] >> 8) + 1) * kScale;  // (0, 1]
    z[half + i] = static_cast<float>(static_cast<int32_t>(bits[half + i] >> 8)) * kScale;
  }
  constexpr int64_t kBlock = 256;
  for (size_t i = 0; i < half; i += kBlock) {
    const auto m = static_cast<Eigen::Index>(std::min<size_t>(kBlock, half - i));
    ArrayMap a(z + i, m), b(z + half + i, m);
    const Eigen::Array<float, Eigen::Dynamic, 1, 0, kBlock, 1> r = (-2.0f * a.log()).sqrt();
    const Eigen::Array<float, Eigen::Dynamic, 1, 0, kBlock, 1> theta = 6.2831853f * b;
    a = r * theta.cos();
    b = r * theta.sin();
  }
}


}  // namespace

MppiExpert::MppiExpert(envs::QuadrotorRoomConfig room, MppiOptions options, uint64_t seed)
    : room_(std::move(room)), o_(options), seed_(seed) {
  if (o_.horizon <= 0 || o_.samples <= 0 || o_.chunk <= 0 || !(o_.temperature > 0))
    throw InputError("MppiExpert: horizon, samples, chunk and temperature must be positive");
  if (room_.max_angle > 0.4 + 1e-12)
    throw InputError("MppiExpert: the rollouts' tan approximation needs max_angle <= 0.4");
  for (int64_t b = 0; b < o_.samples; b += o_.chunk) {
    Chunk c;
    c.begin = b;
    c.size = std::min(o_.chunk, o_.samples - b);
    const size_t n = static_cast<size_t>(o_.horizon * 3 * c.size);
    const size_t padded = (n + 15) / 16 * 16;  // whole lanes, an even count
    c.u.resize(padded);
    c.bits.resize(padded);
    c.state.resize(static_cast<size_t>(6 * c.size));
    c.tmp.resize(static_cast<size_t>(c.size));
    c.cost.resize(static_cast<size_t>(c.size));
    c.num.resize(static_cast<size_t>(3 * o_.horizon));
    chunks_.push_back(std::move(c));
  }
  reset();
}

void MppiExpert::reset() {
  nominal_.assign(static_cast<size_t>(3 * o_.horizon), 0.0);
  const auto hover = room_.hover();
  for (int64_t t = 0; t < o_.horizon; ++t)
    for (int i = 0; i < 3; ++i) nominal_[3 * t + i] = hover[i];
  step_ = 0;
}

void MppiExpert::rollout(Chunk& c, const envs::QuadState& x, uint64_t step) const {
  const Eigen::Index n = c.size;
  const int64_t h = o_.horizon;
  // This chunk's noise: its own seed of (seed, step, chunk).
  Xoshiro8 rng(derive_seed(seed_, SeedPurpose::kMppiSamples, {step, static_cast<uint64_t>(c.begin)}));
  rng.fill(c.bits.data(), c.bits.size());
  box_muller(c.bits.data(), c.u.data(), c.u.size());
  if (c.begin == 0)  // sample 0 is the nominal sequence itself
    for (int64_t t = 0; t < 3 * h; ++t) c.u[static_cast<size_t>(t * n)] = 0.0f;

  const auto lo = room_.lower_bound(), hi = room_.upper_bound(), hover = room_.hover();
  const float dt = static_cast<float>(room_.dt), g = static_cast<float>(room_.gravity);
  const float room = static_cast<float>(room_.room);
  const float inv_angle2 = static_cast<float>(1.0 / (room_.max_angle * room_.max_angle));
  const float wc = static_cast<float>(o_.w_control), wg = static_cast<float>(o_.w_goal),
              wo = static_cast<float>(o_.w_obstacle), sharp = static_cast<float>(o_.sharpness),
              radius = static_cast<float>(room_.obstacle_radius);
  const float gx = static_cast<float>(room_.goal[0]), gy = static_cast<float>(room_.goal[1]),
              gz = static_cast<float>(room_.goal[2]);

  float* s = c.state.data();
  ArrayMap px(s, n), py(s + n, n), pz(s + 2 * n, n), vx(s + 3 * n, n), vy(s + 4 * n, n),
      vz(s + 5 * n, n), cost(c.cost.data(), n), d2(c.tmp.data(), n);
  px.setConstant(static_cast<float>(x[0]));
  py.setConstant(static_cast<float>(x[1]));
  pz.setConstant(static_cast<float>(x[2]));
  vx.setConstant(static_cast<float>(x[3]));
  vy.setConstant(static_cast<float>(x[4]));
  vz.setConstant(static_cast<float>(x[5]));
  cost.setZero();
  for (int64_t t = 0; t < h; ++t) {
    float* ut = c.u.data() + t * 3 * n;
    ArrayMap thrust(ut, n), roll(ut + n, n), pitch(ut + 2 * n, n);
    const auto nom = [&](int i) { return static_cast<float>(nominal_[static_cast<size_t>(3 * t + i)]); };
    thrust = (nom(0) + static_cast<float>(o_.noise_std[0]) * thrust)
                 .max(static_cast<float>(lo[0])).min(static_cast<float>(hi[0]));
    roll = (nom(1) + static_cast<float>(o_.noise_std[1]) * roll)
               .max(static_cast<float>(lo[1])).min(static_cast<float>(hi[1]));
    pitch = (nom(2) + static_cast<float>(o_.noise_std[2]) * pitch)
                .max(static_cast<float>(lo[2])).min(static_cast<float>(hi[2]));
    cost += wc * ((thrust - static_cast<float>(hover[0])).square() +
                  (roll.square() + pitch.square()) * inv_angle2);
    // explicit Euler: positions with the old velocities
    px += dt * vx;
    py += dt * vy;
    pz += dt * vz;
    const auto [ax, ay, az] =
        dynamics::quadrotor_acceleration(thrust, roll, pitch, g, [](const auto& a) { return dynamics::tan_small(a); });
    vx += dt * ax;
    vy += dt * ay;
    vz += dt * az;
    d2 = (px - room_.obstacles[0][0]).square() + (py - room_.obstacles[0][1]).square() +
         (pz - room_.obstacles[0][2]).square();
    for (size_t o = 1; o < room_.obstacles.size(); ++o) {
      const auto& ob = room_.obstacles[o];
      d2 = d2.min((px - static_cast<float>(ob[0])).square() + (py - static_cast<float>(ob[1])).square() +
                  (pz - static_cast<float>(ob[2])).square());
    }
    const auto wall = px.min(room - px).min(py.min(room - py)).min(pz.min(room - pz));
    d2 = (d2.sqrt() - radius).min(wall);  // clearance to the nearest surface
    cost += wg * ((px - gx).square() + (py - gy).square() + (pz - gz).square()).sqrt() +
            wo * (-sharp * d2).exp();
  }
}

envs::QuadAction MppiExpert::act(const envs::QuadState& x) {
  const int64_t nchunks = static_cast<int64_t>(chunks_.size());
  const uint64_t step = step_++;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t i = 0; i < nchunks; ++i) rollout(chunks_[static_cast<size_t>(i)], x, step);

  float best = std::numeric_limits<float>::infinity();
  for (const auto& c : chunks_)
    for (float v : c.cost) best = std::min(best, v);  // NaN costs never win
  const float inv_temp = static_cast<float>(1.0 / o_.temperature);
  const int64_t h = o_.horizon;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t i = 0; i < nchunks; ++i) {
    auto& c = chunks_[static_cast<size_t>(i)];
    const Eigen::Index n = c.size;
    ArrayMap w(c.tmp.data(), n);
    w = (-(ArrayMap(c.cost.data(), n) - best) * inv_temp).exp();
    w = w.isFinite().select(w, 0.0f);
    c.den = static_cast<double>(w.sum());
    for (int64_t r = 0; r < 3 * h; ++r)
      c.num[static_cast<size_t>(r)] = static_cast<double>((w * ArrayMap(c.u.data() + r * n, n)).sum());
  }
  double den = 0;
  std::vector<double> num(static_cast<size_t>(3 * h), 0.0);
  for (const auto& c : chunks_) {  // fixed order: the same sums on any thread count
    den += c.den;
    for (size_t r = 0; r < num.size(); ++r) num[r] += c.num[r];
  }
  if (den > 0)
    for (size_t r = 0; r < num.size(); ++r) nominal_[r] = num[r] / den;
  // (den == 0 only if every cost is NaN: keep the previous nominal.)
  const envs::QuadAction action = envs::clip_action(room_, {nominal_[0], nominal_[1], nominal_[2]});
  // warm start: shift one step, append hover
  std::rotate(nominal_.begin(), nominal_.begin() + 3, nominal_.end());
  const auto hover = room_.hover();
  for (int i = 0; i < 3; ++i) nominal_[static_cast<size_t>(3 * (h - 1) + i)] = hover[i];
  return action;
}

}  // namespace stablebc::experts
