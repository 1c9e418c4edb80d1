#pragma once
/// \file
/// The one seed scheme of the toolkit: every seed is derived from a base seed,
/// a purpose and indices by derive_seed, and every generator is made from a
/// derived seed by make_rng (common/random.h). No code mixes seeds or adds
/// salts of its own; two draws that must be independent differ in purpose or
/// indices, two that must agree (the same test starts for every policy) share
/// them. Changing a purpose's number changes every result that depends on it.
#include <cstdint>
#include <initializer_list>

namespace stablebc {

/// What a seed is for. The numbers are part of the results: never renumber.
enum class SeedPurpose : uint64_t {
  // The experiment runner's seeds of a run (runner/reproduce.h).
  kRunData = 1,        ///< indices (demos, rep): the run's demonstrations, shared by the algorithms
  kRunTraining = 2,    ///< index rep: weights, split, shuffling and data transforms, shared likewise
  kRunEvaluation = 3,  ///< index rep: the test rollouts, shared likewise
  kNestedPool = 4,     ///< index rep: the expert pool of a task whose data nests
  kOwnRounds = 5,      ///< index rep: the rounds an algorithm collects itself (DART)
  kSubject = 6,        ///< index subject: a subject's recording (air hockey's players)
  // Training (seeded by a run's training seed).
  kWeights = 10,           ///< initial weights of a network
  kValidationSplit = 11,   ///< the episodes held out
  kShuffle = 12,           ///< index epoch: the row order of an epoch
  kDataTransform = 13,     ///< an algorithm's data transform (CCIL's perturbations, model)
  kAutoencoder = 14,       ///< the visual task's autoencoder training
  kAutoencoderTest = 15,   ///< the visual task's fresh test images for the autoencoder's report
  kDartLearner = 16,       ///< index round: DART's learner after each round
  kAmountDraw = 17,        ///< the rows drawn from a recording (air hockey's seconds)
  kDemoData = 18,          ///< the toy data of `stablebc demo`
  // Data collection and evaluation (seeded by a data or evaluation seed).
  kDemonstration = 20,     ///< index episode: one expert demonstration (start and expert draws)
  kRollout = 21,           ///< indices (test case, rollout) or (rollout): one test rollout
  kFlightStart = 22,       ///< index flight: a quadrotor start
  kFlightNoise = 23,       ///< index flight: the noise injected into the executed action (DART)
  kMppi = 24,              ///< index flight: the MPPI expert of a flight
  kMppiSamples = 25,       ///< indices (step, chunk): MPPI's sampled control sequences
  kSubjectGame = 26,       ///< index subject: the table and launches of a subject's recording
  kSubjectPlayer = 27,     ///< index subject: the subject's own randomness while recording
  kSubjectRollout = 28,    ///< index rollout: the subject's randomness in the policies' test
  kGameLaunches = 29,      ///< an air-hockey game's launches
  kCameraNoise = 30,       ///< the overhead camera's pixel noise
  kPlayerNoise = 31,       ///< a simulated player's motor noise
  kTestActionNoise = 32,   ///< indices (test case, rollout): noise on a policy's action in a test (the arm)
};

namespace seed_detail {
/// splitmix64's finaliser: a bijection that spreads every input bit.
constexpr uint64_t finalize(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
constexpr uint64_t combine(uint64_t h, uint64_t v) { return finalize(h + 0x9e3779b97f4a7c15ull + finalize(v)); }
}  // namespace seed_detail

/// The seed for `purpose` (and `indices`, in order) under `base`.
constexpr uint64_t derive_seed(uint64_t base, SeedPurpose purpose, std::initializer_list<uint64_t> indices = {}) {
  uint64_t h = seed_detail::combine(seed_detail::finalize(base), static_cast<uint64_t>(purpose));
  for (uint64_t i : indices) h = seed_detail::combine(h, i);
  return h;
}

}  // namespace stablebc
