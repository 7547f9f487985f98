// The fast stepper under the ARGoS-derived profiles (CPFA_ARGOS and
// IANT_ARGOS_*) against the reference stepper: the proximity rays' window and
// the steering tests without atan2 must leave every reading, every decision
// and so the whole world the same, bit for bit. White-box checks of the
// detector on random scenes, then random trials stepped in lockstep.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "argos_state.h"
#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"
#include "proximity_sensor.h"
#include "sim_test_util.h"
#include "world_state.h"

namespace forage::sim {
namespace {

using testing::IantConfig;
using testing::MakeStepperPair;
using testing::RequireSameMetrics;
using testing::SameBits;
using testing::SmallConfig;

constexpr double kPi = 3.141592653589793;

double WrapToPiForTest(double a) { return std::remainder(a, 2 * kPi); }

TEST_CASE("BearingApprox stays within 0.004 rad of atan2 all round", "[sim_core][fast_path]") {
  double worst = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double angle = -kPi + 2 * kPi * k / 200000.0;
    for (double length : {1e-3, 0.27, 7.0}) {
      const double x = length * std::cos(angle), y = length * std::sin(angle);
      double error = std::fabs(BearingApprox(y, x) - std::atan2(y, x));
      error = std::fmin(error, 2 * kPi - error);  // +-pi are the same bearing
      worst = std::fmax(worst, error);
    }
  }
  INFO("largest error " << worst << " rad");
  CHECK(worst < 0.004);
  CHECK(worst > 0.003);  // the polynomial's known error, so the sweep did reach it
  CHECK(BearingApprox(0.0, 0.0) == 0.0);
  CHECK(BearingApprox(0.0, -1.0) == Approx(kPi));
}

// A bare state of `n` robots scattered within `spread` m of the origin, some
// touching or overlapping, under profile CPFA_ARGOS's detector.
WorldState RandomScene(Rng& rng) {
  WorldState s(1);
  s.m.profile = ModelProfile::kCpfaArgos;
  constexpr int kRays[] = {1, 2, 7, 24, 24, 24, 63, 64, 65, 150, kMaxProximityRays};
  s.m.proximity_rays = kRays[rng.Below(11)];
  s.m.robot_radius = rng.Uniform(0.03, 0.15);
  s.m.proximity_range = rng.Uniform(0.01, 0.4);
  s.m.walls = rng.Below(2) == 0;
  const double half = 2.0;
  s.wall_face = half - 0.05;
  s.n = 2 + static_cast<int>(rng.Below(30));
  const double spread = rng.Uniform(0.1, 1.0);
  for (int k = 0; k < s.n; ++k) {
    // Near a wall now and then, so that the rays see it too.
    const double cx = rng.Below(4) == 0 ? s.wall_face - 0.1 : 0.0;
    s.x.push_back(cx + rng.Uniform(-spread, spread));
    s.y.push_back(rng.Uniform(-spread, spread));
    const double heading = rng.Uniform(-kPi, kPi);
    // Headings whose length has drifted from 1, as long runs of turns leave
    // them, and now and then far more than any trial reaches.
    const double length =
        1 + (rng.Below(3) == 0 ? rng.Uniform(-3e-7, 3e-7) : rng.Uniform(-1e-12, 1e-12));
    s.hx.push_back(length * std::cos(heading));
    s.hy.push_back(length * std::sin(heading));
  }
  s.grid.Init(s.n, half, RobotGridCell(s.m));
  for (int k = 0; k < s.n; ++k) {
    s.grid.Update(k, s.x[static_cast<size_t>(k)], s.y[static_cast<size_t>(k)]);
  }
  InitProximityRays(s);
  return s;
}

TEST_CASE("the windowed detector reads what the exhaustive one reads, bit for bit",
          "[sim_core][fast_path][argos]") {
  int64_t readings = 0, nonzero = 0;
  for (int scene = 0; scene < 600; ++scene) {
    Rng rng(MixSeed(0x5E45, static_cast<uint64_t>(scene)));
    WorldState s = RandomScene(rng);
    INFO("scene " << scene << ": " << s.n << " robots, " << s.m.proximity_rays << " rays, radius "
                  << s.m.robot_radius << ", range " << s.m.proximity_range);
    for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
      s.stepper = Stepper::kReference;
      const LocalVector reference = ProximityVector(s, i);
      s.stepper = Stepper::kFast;
      const LocalVector fast = ProximityVector(s, i);
      INFO("robot " << i);
      REQUIRE(SameBits(fast.x, reference.x));
      REQUIRE(SameBits(fast.y, reference.y));
      ++readings;
      if (reference.x != 0 || reference.y != 0) ++nonzero;
    }
  }
  // Most readings saw something: the scenes are crowded on purpose.
  CHECK(nonzero > readings / 2);
}

// Two bodies: robot 0 at the origin with heading `heading` (rad) and heading
// length `length`, robot 1 at (x, y).
WorldState TwoBodies(int rays, double r, double range, double heading, double length, double x,
                     double y) {
  WorldState s(1);
  s.m.profile = ModelProfile::kCpfaArgos;
  s.m.proximity_rays = rays;
  s.m.robot_radius = r;
  s.m.proximity_range = range;
  s.n = 2;
  s.x = {0.0, x};
  s.y = {0.0, y};
  s.hx = {length * std::cos(heading), 1.0};
  s.hy = {length * std::sin(heading), 0.0};
  s.grid.Init(2, 7.5, RobotGridCell(s.m));
  s.grid.Update(0, 0.0, 0.0);
  s.grid.Update(1, x, y);
  InitProximityRays(s);
  return s;
}

TEST_CASE("the windowed detector agrees where a ray grazes a body",
          "[sim_core][fast_path][argos]") {
  // Body 1 placed so that one ray of robot 0 is tangent to it, give or take a
  // hair either side: the rays the window's margin is there for. Headings
  // with lengths drifted far beyond a real trial's.
  int64_t grazes = 0, hits = 0, cases = 0;
  for (int rays : {7, 24, 100}) {
    for (double r : {0.05, 0.085, 0.15}) {
      const double range = 1.2 * r;
      for (double drift : {0.0, -1e-9, 1e-8, -5e-7, 5e-7}) {
        Rng rng(MixSeed(static_cast<uint64_t>(rays), static_cast<uint64_t>(1e4 * r + 1e9 * drift)));
        const double heading = rng.Uniform(-kPi, kPi), length = std::sqrt(1 + drift);
        for (int k = 0; k < rays; ++k) {
          // Ray k's direction and its left normal, as the detector computes them.
          WorldState probe = TwoBodies(rays, r, range, heading, length, 5.0, 5.0);
          const double ux = probe.hx[0] * probe.ray_cos[static_cast<size_t>(k)] -
                            probe.hy[0] * probe.ray_sin[static_cast<size_t>(k)];
          const double uy = probe.hx[0] * probe.ray_sin[static_cast<size_t>(k)] +
                            probe.hy[0] * probe.ray_cos[static_cast<size_t>(k)];
          const double along = rng.Uniform(0.75 * r, range);  // keeps the bodies apart
          for (double side : {1.0, -1.0}) {
            for (double hair :
                 {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-10, -1e-10, 1e-9, -1e-9, 3e-9, -3e-9}) {
              const double off = side * (r + hair);  // centre to the ray's line
              const double x = (r + along) * ux - off * uy, y = (r + along) * uy + off * ux;
              WorldState s = TwoBodies(rays, r, range, heading, length, x, y);
              s.stepper = Stepper::kReference;
              const LocalVector reference = ProximityVector(s, 0);
              s.stepper = Stepper::kFast;
              const LocalVector fast = ProximityVector(s, 0);
              INFO(rays << " rays, r " << r << ", drift " << drift << ", ray " << k << ", hair "
                        << hair);
              REQUIRE(SameBits(fast.x, reference.x));
              REQUIRE(SameBits(fast.y, reference.y));
              ++cases;
              if (hair == 0.0) ++grazes;
              if (reference.x != 0 || reference.y != 0) ++hits;
            }
          }
        }
      }
    }
  }
  // Both outcomes occur: some grazing rays hit, the others saw nothing.
  CHECK(hits > 0);
  CHECK(hits < cases);
  CHECK(grazes > 1000);
}

TEST_CASE("the cheap angle test agrees with atan2 wherever it decides", "[sim_core][fast_path]") {
  int64_t decided = 0;
  for (double threshold : {0.05, 0.2617993877991494, 0.65, 1.0, 1.49}) {
    AngleTest test;
    test.Init(threshold);
    for (double off : {0.0, 1e-16, -1e-16, 1e-15, -1e-15, 1e-13, -1e-13, 1e-11, -1e-11, 5e-10,
                       -5e-10, 2e-9, -2e-9, 1e-8, -1e-8, 1e-6, -1e-6}) {
      for (double sign : {1.0, -1.0}) {
        for (double length : {1e-3, 1.0, 37.0}) {
          const double angle = sign * (threshold + off);
          const double x = length * std::cos(angle), y = length * std::sin(angle);
          const int within = test.Within(y, x);
          const double exact = std::fabs(std::atan2(y, x));
          INFO("threshold " << threshold << ", angle " << angle << ", length " << length);
          if (within == 1) CHECK(exact < threshold);
          if (within == 0) CHECK(exact > threshold);
          // Clear of the margin, it does decide.
          if (std::fabs(off) >= 2e-9) CHECK(within != -1);
          decided += within >= 0 ? 1 : 0;
        }
      }
    }
    // Behind, far off, and dead ahead.
    CHECK(test.Within(0.0, -1.0) == 0);
    CHECK(test.Within(1.0, 0.0) == 0);
    CHECK(test.Within(0.0, 1.0) == 1);
    CHECK(test.Within(0.0, 0.0) == -1);
  }
  CHECK(decided > 0);
  AngleTest off;
  off.Init(1.6);  // beyond the cheap test's range: always atan2
  CHECK(off.Within(0.0, 1.0) == -1);
}

// A random, valid trial under a random ARGoS-derived profile, with the
// detector's and the steering's constants far from the profile's values.
TrialConfig RandomProfileConfig(Rng& rng) {
  for (;;) {
    const int which = static_cast<int>(rng.Below(3));
    constexpr int kRobots[] = {1, 3, 8, 16, 32, 64};
    const int robots = kRobots[rng.Below(6)];
    const double seconds = rng.Uniform(20.0, 80.0);
    TrialConfig c;
    if (which == 0) {
      c = SmallConfig(Algorithm::kCpfa, robots, 256, seconds);
      c.model.profile = ModelProfile::kCpfaArgos;
    } else if (which == 1) {
      c = IantConfig(ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, robots, seconds);
    } else {
      c = IantConfig(ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, robots, seconds);
    }
    ModelConstants& m = c.model;
    // POWER_LAW_COPIES (the IANT profiles' layout) places multiples of 256.
    c.targets =
        which == 0 ? static_cast<int>(rng.Below(600)) : 256 * static_cast<int>(rng.Below(3));
    m.arena_size = rng.Uniform(4.0, 15.0);
    m.proximity_rays = rng.Below(3) == 0 ? 1 + static_cast<int>(rng.Below(200)) : 24;
    m.proximity_range = rng.Uniform(0.02, 0.3);
    m.proximity_clear_length = rng.Uniform(0.001, 0.2);
    m.collision_half_angle = rng.Below(5) == 0 ? rng.Uniform(1.4, 3.0) : rng.Uniform(0.05, 1.0);
    m.heading_tolerance = rng.Below(5) == 0 ? rng.Uniform(1.4, 3.0) : rng.Uniform(0.07, 1.0);
    m.walls = rng.Below(4) != 0;
    if (Validate(c).empty()) return c;
  }
}

std::string Describe(const TrialConfig& c) {
  std::ostringstream out;
  out << "profile " << static_cast<int>(c.model.profile) << " robots=" << c.robots
      << " arena=" << c.model.arena_size << " rays=" << c.model.proximity_rays
      << " range=" << c.model.proximity_range << " clear=" << c.model.proximity_clear_length
      << " sector=" << c.model.collision_half_angle << " tolerance=" << c.model.heading_tolerance
      << " walls=" << c.model.walls;
  return out.str();
}

TEST_CASE("the fast stepper matches the reference on every tick under the ARGoS-derived profiles",
          "[sim_core][fast_path][argos][iant]") {
  constexpr int kCases = 60;
  int64_t cases_per_profile[3] = {};
  int64_t robot_ticks = 0;
  int64_t collision_ticks = 0;
  for (int k = 0; k < kCases; ++k) {
    Rng rng(MixSeed(0xA6F5, static_cast<uint64_t>(k)));
    const TrialConfig config = RandomProfileConfig(rng);
    const GenomeBounds bounds;
    double genes[kGenomeSize];
    for (int g = 0; g < kGenomeSize; ++g) genes[g] = rng.Uniform(bounds.lower[g], bounds.upper[g]);
    const Genome genome = GenomeFromArray(genes);
    const uint64_t seed = rng.NextU64();
    INFO("case " << k << ": " << Describe(config));
    std::string error;
    const auto fast = World::Create(config, genome, seed, &error, Stepper::kFast);
    const auto reference = World::Create(config, genome, seed, &error, Stepper::kReference);
    if (!fast || !reference) {  // robots that cannot be placed fail both alike
      CHECK(!fast);
      CHECK(!reference);
      continue;
    }
    while (reference->tick() < reference->total_ticks()) {
      fast->Step();
      reference->Step();
      if (fast->StateDigest() != reference->StateDigest()) {
        FAIL("first difference after tick " << reference->tick());
      }
    }
    ++cases_per_profile[config.model.profile == ModelProfile::kCpfaArgos       ? 0
                        : config.model.profile == ModelProfile::kIantArgosCpfa ? 1
                                                                               : 2];
    const TrialMetrics metrics = reference->Metrics();
    RequireSameMetrics(fast->Metrics(), metrics);
    robot_ticks += reference->total_ticks() * reference->robot_count();
    collision_ticks += std::llround(metrics.collision_seconds / reference->tick_seconds());
  }
  // Every profile ran, and the cases did exercise the detector: robots met
  // one another or the walls.
  for (int64_t cases : cases_per_profile) CHECK(cases >= kCases / 6);
  CHECK(robot_ticks > 300000);
  CHECK(collision_ticks > robot_ticks / 100);
}

TEST_CASE("the fast steering test defers to atan2 at the heading tolerance's edge",
          "[sim_core][fast_path][iant]") {
  // A destination at the tolerance, give or take less than the fast test's
  // margin, either side: the reference's atan2s decide, and both steppers
  // must turn (or not) alike on the next tick.
  const ModelProfile profile = GENERATE(ModelProfile::kIantArgosCpfa, ModelProfile::kIantArgosMpfa);
  const Algorithm algorithm =
      profile == ModelProfile::kIantArgosCpfa ? Algorithm::kCpfa : Algorithm::kMpfa;
  const TrialConfig config = IantConfig(profile, algorithm, 1, 10);
  const double tolerance = config.model.heading_tolerance;
  for (double offset : {-1e-8, -2e-9, -1e-10, -1e-15, 0.0, 1e-15, 1e-10, 2e-9, 1e-8}) {
    for (double side : {1.0, -1.0}) {
      const double bearing = side * (tolerance + offset);
      INFO("bearing " << bearing << " rad (tolerance " << tolerance << ")");
      const auto [fast, reference] = MakeStepperPair(config, Genome{}, 3);
      // The tick drives straight on (the drive of the tick before) and then
      // steers from where that leaves the robot.
      const double travel = config.model.forward_speed / config.model.ticks_per_second;
      for (World* w : {fast.get(), reference.get()}) {
        w->Step();  // the first tick only picks the edge walk
        w->PlaceRobotForTest(0, {0.0, 0.0}, 0.0, RobotMode::kDeparting,
                             {travel + 2 * std::cos(bearing), 2 * std::sin(bearing)}, false);
        w->Step();
        w->Step();  // the heading shows the drive chosen
      }
      // Clear of rounding, the reference turns beyond the tolerance only.
      const bool turned = reference->Robot(0).heading != 0.0;
      if (std::fabs(offset) >= 1e-10) CHECK(turned == (offset > 0));
      CHECK(fast->StateDigest() == reference->StateDigest());
    }
  }
}

TEST_CASE("the fast steering test defers to atan2 with the destination dead behind",
          "[sim_core][fast_path][iant]") {
  // Within a hair of +-pi the reference's wrapped error may land on either
  // side; the side of the turn must follow it.
  const TrialConfig config = IantConfig(ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, 1, 10);
  const double v = config.model.forward_speed;
  const double travel = (v + v) / 2 * (1.0 / config.model.ticks_per_second);  // as IantRobots
  int left = 0, right = 0;
  for (int k = 0; k < 64; ++k) {
    const double heading = -kPi + 2 * kPi * (k + 0.5) / 64;
    for (double hair : {0.0, 1e-16, -1e-16, 4e-16, -4e-16, 1e-15, -1e-15, 1e-7, -1e-7}) {
      const double bearing = heading + kPi + hair;
      const auto [fast, reference] = MakeStepperPair(config, Genome{}, 3);
      for (World* w : {fast.get(), reference.get()}) {
        w->Step();
        const double x = std::cos(heading) * travel, y = std::sin(heading) * travel;
        w->PlaceRobotForTest(0, {0.0, 0.0}, heading, RobotMode::kDeparting,
                             {x + 2 * std::cos(bearing), y + 2 * std::sin(bearing)}, false);
        w->Step();
        w->Step();
      }
      INFO("heading " << heading << ", hair " << hair);
      CHECK(fast->StateDigest() == reference->StateDigest());
      const double turn = WrapToPiForTest(reference->Robot(0).heading - heading);
      (turn > 0 ? left : right) += 1;
    }
  }
  CHECK(left > 0);  // both sides occur
  CHECK(right > 0);
}

}  // namespace
}  // namespace forage::sim
