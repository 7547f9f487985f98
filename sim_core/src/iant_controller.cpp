// The IANT_ARGOS_* profiles' controller and tick (iant_controller.h).
#include "iant_controller.h"

#include <algorithm>
#include <cmath>

#include "argos_motion.h"
#include "controller.h"
#include "iant_motion.h"

namespace forage::sim {

namespace {

constexpr double kPi = 3.141592653589793;
// Search steps and edge destinations are pulled this far inside the forage range.
constexpr double kBoundsInset = 0.2;  // m
// The edge rule treats a robot this close to a border as standing on it.
constexpr double kAtEdge = 0.1;  // m

bool IsCpfa(const WorldState& s) { return s.m.profile == ModelProfile::kIantArgosCpfa; }

double Inset(const WorldState& s, double v) {
  const double limit = s.forage_range - kBoundsInset;
  return std::clamp(v, -limit, limit);
}

void SetInsetDestination(WorldState& s, size_t i, double x, double y) {
  SetDestination(s, static_cast<int>(i), Inset(s, x), Inset(s, y));
}

bool Within(const WorldState& s, size_t i, double tolerance) {
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  return dx * dx + dy * dy < tolerance * tolerance;
}

// The next step of the walk, always drawing the uninformed turn first.
void NextStep(WorldState& s, size_t i) {
  const double g = s.genome.usv * s.rng.Normal();
  double turn = g;
  if (s.informed[i]) {
    const double decay = std::exp(-s.genome.risd * s.search_steps[i]++);
    switch (s.m.informed_search_rule) {
      case InformedSearchRule::kAngleDecay:
        turn = WrapAngle(g + (2 * kPi - g) * decay);
        break;
      case InformedSearchRule::kDeterministicDecay:
        turn = WrapAngle(2 * kPi * decay);
        break;
      case InformedSearchRule::kSigmaDecay:
        turn = (s.genome.usv + (2 * kPi - s.genome.usv) * decay) * s.rng.Normal();
        break;
    }
  }
  const double heading = HeadingAngle(s, i) + turn;
  SetInsetDestination(s, i, s.x[i] + s.m.search_step * std::cos(heading),
                      s.y[i] + s.m.search_step * std::sin(heading));
}

void Depart(WorldState& s, size_t i, bool decide) {
  if (s.informed[i]) {
    if (Within(s, i, s.m.arrival_tolerance)) {
      s.mode[i] = RobotMode::kSearching;
      s.search_steps[i] = 0;
    }
    return;
  }
  if (decide && s.rng.Uniform() < s.genome.pss) {
    s.mode[i] = RobotMode::kSearching;
    s.search_steps[i] = 0;
    SetDestination(s, static_cast<int>(i), s.x[i], s.y[i]);
  } else if (Within(s, i, s.m.arrival_tolerance)) {
    SetEdgeDestination(s, i);
  }
}

// Returns true on a pickup.
bool Search(WorldState& s, size_t i, bool decide, bool scan, int64_t tick1) {
  if (scan) {
    const int target = TargetInReach(s, i);
    if (target >= 0) {
      PickUp(s, static_cast<int>(i), target);
      // The pause: the controller rests, and the command of this tick's
      // steering step keeps driving the wheels.
      s.iant.wait_until[i] = tick1 + s.iant.pause_ticks;
      return true;
    }
  }
  if (decide && s.rng.Uniform() < s.genome.prn) {
    StartReturn(s, static_cast<int>(i));
  } else if (Within(s, i, s.m.arrival_tolerance)) {
    NextStep(s, i);
  }
  return false;
}

void Return(WorldState& s, size_t i, int64_t tick1) {
  if (!StrictlyInReturnNest(s, i)) return;
  // The clock of this step (s.tick + 1 = tick1), as pheromone_now() reads it after the step.
  const double pheromone_now = static_cast<double>(tick1 / s.iant.pheromone_clock_ticks);
  ArriveAtNest(s, static_cast<int>(i), pheromone_now);
  if (!s.informed[i]) {
    // That code's edge rule rather than the uniform border point ArriveAtNest drew.
    SetEdgeDestination(s, i);
  } else if (IsCpfa(s)) {
    // The CPFA code pulls fidelity and waypoint destinations inside too.
    SetInsetDestination(s, i, s.dest_x[i], s.dest_y[i]);
  }
}

void ControlIantRobot(WorldState& s, size_t i, int64_t tick1, bool decide, bool scan) {
  if (s.iant.wait_until[i] > tick1) return;  // pickup pause
  if (!s.iant.started[i]) {
    s.iant.started[i] = 1;
    SetEdgeDestination(s, i);
    return;
  }
  switch (s.mode[i]) {
    case RobotMode::kDeparting:
      Depart(s, i, decide);
      break;
    case RobotMode::kSearching:
      Search(s, i, decide, scan, tick1);
      break;
    case RobotMode::kReturning:
      Return(s, i, tick1);
      break;
  }
  Steer(s, i, tick1);
}

}  // namespace

void SetEdgeDestination(WorldState& s, size_t i) {
  Rng& rng = s.rng;
  const double r = s.forage_range;
  double x = rng.Uniform(-r, r), y = rng.Uniform(-r, r);
  bool force_y_edge = false;
  if (s.x[i] > r - kAtEdge) {
    x = -r;
  } else if (s.x[i] < -r + kAtEdge) {
    x = r;
  } else if (rng.Uniform() < 0.5) {
    x = -r;
  } else if (rng.Uniform() < 0.5) {
    x = r;
  } else {
    force_y_edge = true;
  }
  // That code assigns the opposite y edge to x here (a slip kept as it is).
  if (s.y[i] > r - kAtEdge) {
    x = -r;
  } else if (s.y[i] < -r + kAtEdge) {
    x = r;
  } else if (rng.Uniform() < 0.5) {
    y = -r;
  } else if (rng.Uniform() < 0.5) {
    y = r;
  } else if (force_y_edge) {
    y = rng.Uniform() < 0.5 ? -r : r;
  }
  s.informed[i] = 0;
  SetInsetDestination(s, i, x, y);
}

void IantStep(WorldState& s) {
  for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
    if (!s.frozen[i]) ApplyDrive(s, i);
  }
  const int64_t tick1 = s.tick + 1;  // the code's clock reads 1 at the first control step
  const bool decide = tick1 % s.decision_ticks == 0;
  // The CPFA code scans on the ticks the MPFA code does not (a slip kept as it is).
  const bool on_scan_tick = tick1 % s.scan_ticks == 0;
  // (With a scan every tick, it scans every tick.)
  const bool scan = IsCpfa(s) && s.scan_ticks > 1 ? !on_scan_tick : on_scan_tick;
  for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
    if (s.frozen[i]) continue;
    ControlIantRobot(s, i, tick1, decide, scan);
    CountModeTick(s, i);
  }
  s.pheromones.Expire(static_cast<double>(tick1 / s.iant.pheromone_clock_ticks));
  ++s.tick;
}

}  // namespace forage::sim
