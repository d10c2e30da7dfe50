#pragma once
// The learner's random stream: a 64-bit Mersenne Twister with its own uniform and normal draws,
// so that every consumer (exploration, HER sampling, weights, initialisation) takes an explicit
// generator seeded from the run's seed, and a checkpoint can save and restore it exactly.

#include <cstdint>
#include <random>
#include <string>

namespace nsr::rl {

// A seed derived from a run's seed and two indices (e.g. worker and cycle) by SplitMix64
// mixing: different indices give unrelated streams, the same ones the same stream.
constexpr std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  std::uint64_t z = seed;
  for (std::uint64_t part : {a, b}) {
    z += 0x9E3779B97F4A7C15ull + part;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
  }
  return z;
}

// A seeded random stream. Draws depend only on the seed and the sequence of calls.
class Random {
 public:
  // A stream started from `seed`.
  explicit Random(std::uint64_t seed = 0) : engine_(seed) {}

  // A raw 64-bit draw.
  std::uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1), with 53 random bits.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Uniform integer in [0, n); n must be positive.
  int uniform_int(int n) { return int(uniform() * double(n)); }
  // Standard normal draw (Box-Muller on two uniform draws; nothing is cached between calls, so
  // the state is the engine's alone).
  double normal();

  // The engine's state as text, and back (for checkpoints). `restore` throws
  // std::invalid_argument on text that is not a saved state.
  std::string save() const;
  void restore(const std::string& state);

 private:
  std::mt19937_64 engine_;  // the stream
};

}  // namespace nsr::rl
