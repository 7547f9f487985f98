// The deterministic random number generator (rng.h).
#include "forage/sim_core/rng.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "forage/sim_core/world.h"

namespace forage::sim {
namespace {

TEST_CASE("SplitMix64 matches the reference generator's first output for state 0",
          "[sim_core][rng]") {
  uint64_t state = 0;
  CHECK(SplitMix64(state) == 0xE220A8397B1DCDAFull);
  CHECK(state == 0x9E3779B97F4A7C15ull);
}

TEST_CASE("the generator matches the reference xoshiro256 outputs for state 1, 2, 3, 4",
          "[sim_core][rng]") {
  Rng rng(0);
  const uint64_t state[4] = {1, 2, 3, 4};
  rng.SetState(state);
  CHECK(rng.NextU64() == 11520ull);
  CHECK(rng.NextU64() == 0ull);
  CHECK(rng.NextU64() == 1509978240ull);
  CHECK(rng.NextU64() == 1215971899390074240ull);
}

// Golden values: a change to the seeding or the generator changes every
// trial's outcome, so it must be deliberate (update these numbers then).
TEST_CASE("seed 42 gives the pinned first outputs", "[sim_core][rng][golden]") {
  Rng rng(42);
  const uint64_t expected[5] = {0x15780B2E0C2EC716ull, 0x6104D9866D113A7Eull, 0xAE17533239E499A1ull,
                                0xECB8AD4703B360A1ull, 0xFDE6DC7FE2EC5E64ull};
  for (uint64_t e : expected) CHECK(rng.NextU64() == e);

  Rng uniform(42);
  CHECK(uniform.Uniform() == 0x1.5780b2e0c2ecp-4);
  CHECK(uniform.Uniform() == 0x1.84136619b444ep-2);
  CHECK(uniform.Uniform() == 0x1.5c2ea66473c93p-1);

  Rng below(42);
  const uint32_t expected_below[8] = {0, 3, 6, 9, 9, 7, 7, 8};
  for (uint32_t e : expected_below) CHECK(below.Below(10) == e);

  Rng normal(42);
  CHECK(normal.Normal() == Approx(-0.30326306467873798).epsilon(1e-12));
  CHECK(normal.Normal() == Approx(1.3438117634372806).epsilon(1e-12));
  CHECK(normal.Normal() == Approx(0.38346179126769431).epsilon(1e-12));
}

TEST_CASE("Uniform draws are at least 0 and below 1 with mean one half", "[sim_core][rng]") {
  Rng rng(7);
  double sum = 0.0, lo = 1.0, hi = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  CHECK(sum / n == Approx(0.5).margin(0.005));
  CHECK(lo < 0.001);
  CHECK(hi > 0.999);
}

TEST_CASE("Uniform(lo, hi) draws are at least lo and below hi", "[sim_core][rng]") {
  Rng rng(8);
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.Uniform(-2.5, 4.0);
    REQUIRE(u >= -2.5);
    REQUIRE(u < 4.0);
  }
}

TEST_CASE("Below(n) stays below n and hits every value about equally often", "[sim_core][rng]") {
  Rng rng(9);
  for (uint32_t n : {1u, 2u, 3u, 7u, 1000u, 2147483649u, 4294967295u}) {
    for (int i = 0; i < 2000; ++i) REQUIRE(rng.Below(n) < n);
  }
  std::vector<int> counts(5, 0);
  const int draws = 100000;
  for (int i = 0; i < draws; ++i) ++counts[rng.Below(5)];
  for (int c : counts) CHECK(c == Approx(draws / 5).margin(draws / 5 * 0.03));
}

TEST_CASE("Normal has mean 0 and standard deviation 1 over 100k draws", "[sim_core][rng]") {
  Rng rng(10);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0;
  int beyond_two_sd = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    REQUIRE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    if (std::fabs(z) > 2.0) ++beyond_two_sd;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  CHECK(mean == Approx(0.0).margin(0.015));
  CHECK(sd == Approx(1.0).margin(0.015));
  // A normal variable exceeds 2 sd with probability 0.0455.
  CHECK(beyond_two_sd / static_cast<double>(n) == Approx(0.0455).margin(0.004));

  Rng scaled(11);
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += scaled.Normal(3.0, 0.5);
  CHECK(s / n == Approx(3.0).margin(0.01));
}

TEST_CASE("Exponential(rate) has mean 1 / rate", "[sim_core][rng]") {
  Rng rng(12);
  const int n = 100000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = rng.Exponential(5.0);
    REQUIRE(e >= 0.0);
    sum += e;
  }
  CHECK(sum / n == Approx(0.2).margin(0.004));
}

TEST_CASE("restoring a saved state replays the same stream", "[sim_core][rng]") {
  Rng rng(13);
  for (int i = 0; i < 17; ++i) rng.NextU64();
  uint64_t state[4];
  rng.GetState(state);
  std::vector<uint64_t> first;
  for (int i = 0; i < 10; ++i) first.push_back(rng.NextU64());
  Rng other(999);
  other.SetState(state);
  for (uint64_t v : first) CHECK(other.NextU64() == v);
}

TEST_CASE("different seeds give different streams", "[sim_core][rng]") {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.NextU64() == b.NextU64() ? 1 : 0;
  CHECK(equal == 0);
}

TEST_CASE("MixSeed depends on the order of its keys and TrialSeed on every key",
          "[sim_core][rng]") {
  CHECK(MixSeed(1, 2) != MixSeed(2, 1));
  CHECK(MixSeed(1, 2, 3) != MixSeed(1, 3, 2));
  std::set<uint64_t> seeds;
  for (uint64_t run = 0; run < 4; ++run) {
    for (uint64_t domain = 0; domain < 4; ++domain) {
      for (uint64_t trial = 0; trial < 16; ++trial) seeds.insert(TrialSeed(run, domain, trial));
    }
  }
  CHECK(seeds.size() == 4u * 4u * 16u);
  CHECK(TrialSeed(5, 6, 7) == TrialSeed(5, 6, 7));
}

}  // namespace
}  // namespace forage::sim
