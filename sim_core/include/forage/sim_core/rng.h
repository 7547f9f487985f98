// Deterministic random numbers for the simulation (docs/model.md, Randomness
// and determinism). Everything here is our own code: the std:: distributions are
// implementation-defined and must not feed results. The transforms use only
// IEEE arithmetic and libm's log/sqrt/cos, so the same build gives the same
// stream on every machine.
#ifndef FORAGE_SIM_CORE_RNG_H_
#define FORAGE_SIM_CORE_RNG_H_

#include <cmath>
#include <cstdint>

namespace forage::sim {

// SplitMix64 step: a fixed 64-bit mix, used to derive seeds and to seed Rng.
inline uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Mixes a list of 64-bit keys into one seed (order matters).
inline uint64_t MixSeed(uint64_t a, uint64_t b) {
  uint64_t s = a;
  uint64_t h = SplitMix64(s);
  s = h ^ b;
  return SplitMix64(s);
}
inline uint64_t MixSeed(uint64_t a, uint64_t b, uint64_t c) { return MixSeed(MixSeed(a, b), c); }

// The seed of trial `trial_index` in a seed `domain` (a generation, or the
// evaluation domain below) of a run seeded with `run_seed`: a fixed SplitMix64
// mix, identical on master and workers.
inline uint64_t TrialSeed(uint64_t run_seed, uint64_t domain, uint64_t trial_index) {
  return MixSeed(run_seed, domain, trial_index);
}

// The seed domain of forage-sim's evaluations outside evolution (run, compare,
// bench, and reproduce-paper's fresh placements). GA generations use their
// generation number as the domain, so the two never share a placement.
inline constexpr uint64_t kEvaluationSeedDomain = 0xE7A1000000000000ull;

// The seed domain of a run's validation step (the best genomes re-evaluated on
// fresh placements after the last generation): apart from the generations
// and from forage-sim's evaluations.
inline constexpr uint64_t kValidationSeedDomain = 0x7A11DA7E00000000ull;

// xoshiro256** (Blackman & Vigna), seeded through SplitMix64.
// Not thread-safe: one instance per trial (or per stream).
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t s = seed;
    for (uint64_t& word : s_) word = SplitMix64(s);
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  // Uniform integer in [0, n). REQUIRES: n > 0. Lemire's multiply-shift with
  // rejection, so every value is equally likely.
  uint32_t Below(uint32_t n) {
    uint64_t m = (NextU64() >> 32) * n;
    uint32_t low = static_cast<uint32_t>(m);
    if (low < n) {
      const uint32_t threshold = static_cast<uint32_t>(-n) % n;
      while (low < threshold) {
        m = (NextU64() >> 32) * n;
        low = static_cast<uint32_t>(m);
      }
    }
    return static_cast<uint32_t>(m >> 32);
  }

  // Standard normal by Box–Muller (one value per call; the pair's second
  // value is dropped so that the stream position never depends on history).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

  double Normal(double mean, double sd) { return mean + sd * Normal(); }

  // Exponential with the given rate (mean 1 / rate). REQUIRES: rate > 0.
  double Exponential(double rate) { return -std::log(1.0 - Uniform()) / rate; }

  // The whole state, for checkpoints.
  void GetState(uint64_t out[4]) const {
    for (int i = 0; i < 4; ++i) out[i] = s_[i];
  }
  void SetState(const uint64_t in[4]) {
    for (int i = 0; i < 4; ++i) s_[i] = in[i];
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_RNG_H_
