// The runtime's act() allocates nothing: every operator new, malloc, calloc,
// realloc and aligned allocation of this process is counted (glibc's allocator behind them), and
// 100,000 calls of act() on a policy of the intersection's shape and on one
// with the visual task's encoder must add none. Its own executable, without
// LibTorch or gtest, so that nothing else in the process allocates in the
// loop. Exit code 0: no allocation; 1: allocations, with their count.
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "stablebc/runtime/policy_runtime.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);
extern "C" void* __libc_memalign(size_t, size_t);

namespace {
std::atomic<long> allocations{0};
}

extern "C" void* malloc(size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
extern "C" void* memalign(size_t alignment, size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
extern "C" void* aligned_alloc(size_t alignment, size_t n) { return memalign(alignment, n); }
extern "C" int posix_memalign(void** p, size_t alignment, size_t n) {
  *p = memalign(alignment, n);
  return *p ? 0 : ENOMEM;
}
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(size_t n) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

namespace {

using stablebc::runtime::PolicyWeights;

PolicyWeights::Layer random_layer(int64_t out, int64_t in, std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 0.3f);
  PolicyWeights::Layer l;
  l.out = out, l.in = in;
  for (int64_t i = 0; i < out * in; ++i) l.weight.push_back(n(rng));
  for (int64_t i = 0; i < out; ++i) l.bias.push_back(n(rng));
  return l;
}

PolicyWeights policy(int64_t nx, int64_t ny, int64_t nu, bool encoder, bool tanh, std::mt19937& rng) {
  PolicyWeights w;
  w.nx = nx, w.ny = ny, w.nu = nu;
  w.activation = tanh ? stablebc::runtime::Activation::kTanh : stablebc::runtime::Activation::kReLU;
  int64_t code = ny;
  if (encoder) {
    w.encoder = {random_layer(64, ny, rng), random_layer(10, 64, rng)};
    w.pixel_scale = 255;
    code = 10;
  }
  w.layers = {random_layer(64, nx + code, rng), random_layer(64, 64, rng), random_layer(nu, 64, rng)};
  w.input_mean.assign(static_cast<size_t>(nx + code), 0.1f);
  w.input_std.assign(static_cast<size_t>(nx + code), 2.0f);
  w.output_scale.assign(static_cast<size_t>(nu), 1.5f);
  w.output_offset.assign(static_cast<size_t>(nu), -0.2f);
  return w;
}

template <class Scalar>
long allocations_in_calls(const PolicyWeights& w, long calls) {
  stablebc::runtime::PolicyRuntime<Scalar> rt(w);
  std::vector<Scalar> state(static_cast<size_t>(rt.state_size())), action(static_cast<size_t>(rt.nu()));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (auto& s : state) s = static_cast<Scalar>(u(rng));
  const long before = allocations.load();
  Scalar sum = 0;
  for (long i = 0; i < calls; ++i) {
    state[static_cast<size_t>(i % rt.state_size())] += Scalar(1e-3);
    rt.act(state.data(), action.data());
    sum += action[0];
  }
  const long during = allocations.load() - before;
  std::printf("  %s, %s: %ld calls, %ld allocations (sum of actions %.6g)\n", sizeof(Scalar) == 4 ? "float" : "double",
              w.encoder.empty() ? "no encoder" : "encoder", calls, during, static_cast<double>(sum));
  return during;
}

}  // namespace

int main() {
  // The counter counts: one new is one allocation (a counter stuck at zero would prove nothing).
  const long start = allocations.load();
  auto* probe = new std::vector<int>(100);
  const long seen = allocations.load() - start;
  delete probe;
  if (seen < 1) {
    std::printf("the allocation counter does not count (saw %ld for a new vector)\n", seen);
    return 1;
  }
  std::mt19937 rng(1);
  const auto plain = policy(2, 2, 2, false, false, rng);
  const auto tanh = policy(6, 0, 3, false, true, rng);
  const auto visual = policy(2, 441, 2, true, false, rng);
  long total = 0;
  for (const auto* w : {&plain, &tanh, &visual}) {
    total += allocations_in_calls<float>(*w, 100000);
    total += allocations_in_calls<double>(*w, 100000);
  }
  if (total != 0) {
    std::printf("act() allocated %ld times\n", total);
    return 1;
  }
  std::printf("act(): no allocation in 600,000 calls\n");
  return 0;
}
