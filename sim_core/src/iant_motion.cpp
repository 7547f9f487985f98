// Motion of the IANT_ARGOS_* profiles (iant_motion.h).
#include "iant_motion.h"

#include <cmath>

#include "argos_motion.h"
#include "body_motion.h"
#include "proximity_sensor.h"

namespace forage::sim {

namespace {

// Collisions this near the arena's edge are not counted: the paper's code
// leaves them out of its collision figure. Its MPFA measures from the half-size
// cast to an integer (7 m in the 15-m arena, not 7.5 m), its CPFA from the
// border itself.
constexpr double kUncountedEdgeMpfa = 0.3;   // m
constexpr double kUncountedEdgeCpfa = 0.25;  // m

double CountedCollisionEdge(const ModelConstants& m) {
  return m.profile == ModelProfile::kIantArgosCpfa
             ? m.arena_size / 2 - kUncountedEdgeCpfa
             : std::floor(m.arena_size / 2) - kUncountedEdgeMpfa;
}

constexpr int D(Drive d) { return static_cast<int>(d); }
constexpr int kDrives = D(Drive::kCount);

// atan2(y, x) > 0 for |x| <= 1: 1 or 0, or -1 (ask atan2) for y within
// 1e-300 of zero, where the sign of a zero or an underflow decides.
int AngleIsPositive(double y) {
  if (std::fabs(y) > 1e-300) return y > 0 ? 1 : 0;
  return -1;
}

}  // namespace

void IantRobots::Init(int robots, const ModelConstants& m, double dt) {
  const size_t n = static_cast<size_t>(robots);
  drive.assign(n, Drive::kStraight);
  wait_until.assign(n, 0);
  straight_until.assign(n, 0);
  started.assign(n, 0);
  // Wheels (left, right) in m/s for each drive; v = mean, yaw rate = difference / track.
  const double v = m.forward_speed, t = m.turn_wheel_speed;
  const double outer = m.avoid_outer_wheel, inner = m.avoid_inner_wheel;
  const double wheels[kDrives][2] = {{v, v}, {-t, t}, {t, -t}, {inner, outer}, {outer, inner}};
  for (int d = 0; d < kDrives; ++d) {
    const double left = wheels[d][0], right = wheels[d][1];
    travel[d] = (left + right) / 2 * dt;
    const double turn = (right - left) / m.wheel_track * dt;
    turn_cos[d] = std::cos(turn);
    turn_sin[d] = std::sin(turn);
  }
  sector.Init(m.collision_half_angle);
  heading.Init(m.heading_tolerance);
  counted_edge = CountedCollisionEdge(m);
  pause_ticks = std::llround(m.pickup_pause * m.ticks_per_second);
  pheromone_clock_ticks =
      std::max<int64_t>(1, std::llround(m.pheromone_clock * m.ticks_per_second));
}

void ApplyDrive(WorldState& s, size_t i) {
  const IantRobots& a = s.iant;
  const int d = D(a.drive[i]);
  if (a.travel[d] != 0.0) MoveBody(s, i, s.hx[i] * a.travel[d], s.hy[i] * a.travel[d]);
  if (a.turn_sin[d] != 0.0) {
    const double c = a.turn_cos[d], sn = a.turn_sin[d];
    const double hx = s.hx[i], hy = s.hy[i];
    s.hx[i] = c * hx - sn * hy;
    s.hy[i] = sn * hx + c * hy;
  }
}

void Steer(WorldState& s, size_t i, int64_t tick1) {
  IantRobots& a = s.iant;
  const bool fast = s.stepper == Stepper::kFast;
  const LocalVector v = ProximityVector(s, i);
  const double length = std::sqrt(v.x * v.x + v.y * v.y);
  // Clear: a vector ahead (within the half-angle) shorter than the clear
  // length. Anything beside or behind, however faint, is a collision. The
  // fast stepper decides without atan2 where it can (the same answers).
  int ahead = length > 0 ? -1 : 1;  // a zero vector has angle 0
  int left = length > 0 ? -1 : 0;
  if (fast && length > 0) {
    // At or beyond the clear length the angle does not matter.
    ahead = length < s.m.proximity_clear_length ? a.sector.Within(v.y, v.x) : 0;
    left = AngleIsPositive(v.y);  // readings are at most 1, so |v.x| <= 1
  }
  if (ahead < 0 || left < 0) {
    const double angle = length > 0 ? std::atan2(v.y, v.x) : 0.0;
    ahead = std::fabs(angle) <= s.m.collision_half_angle ? 1 : 0;
    left = angle > 0 ? 1 : 0;
  }
  const bool clear = ahead == 1 && length < s.m.proximity_clear_length;
  if (!clear) {
    const double edge = a.counted_edge;
    if (std::fabs(s.x[i]) < edge && std::fabs(s.y[i]) < edge) ++s.collision_ticks[i];
    a.drive[i] = left ? Drive::kArcRight : Drive::kArcLeft;  // away from the obstacle
    const double window =
        s.m.straight_run_min + (s.m.straight_run_max - s.m.straight_run_min) * s.rng.Uniform();
    a.straight_until[i] = tick1 + static_cast<int64_t>(std::floor(window * s.m.ticks_per_second));
    return;
  }
  const bool may_turn = tick1 > a.straight_until[i];
  if (!may_turn) {
    a.drive[i] = Drive::kStraight;
    return;
  }
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  // error = heading - bearing: its cosine and sine, times |h| |d|, are the dot
  // product and minus the cross product.
  const double cross = s.hx[i] * dy - s.hy[i] * dx, dot = s.hx[i] * dx + s.hy[i] * dy;
  int within = fast ? a.heading.Within(cross, dot) : -1;
  // Beyond the tolerance the turn's side is the sign of the error, certain
  // unless the error lies within 1e-6 rad of +-pi, where wrapping may flip it.
  if (within == 0 && dot <= 0 && cross * cross <= (cross * cross + dot * dot) * 1e-12) within = -1;
  if (within < 0) {
    const double error = WrapToPi(HeadingAngle(s, i) - std::atan2(dy, dx));
    if (error <= -s.m.heading_tolerance) {
      a.drive[i] = Drive::kTurnLeft;
    } else if (error >= s.m.heading_tolerance) {
      a.drive[i] = Drive::kTurnRight;
    } else {
      a.drive[i] = Drive::kStraight;
    }
    return;
  }
  if (within == 1) {
    a.drive[i] = Drive::kStraight;
  } else {
    a.drive[i] = cross > 0 ? Drive::kTurnLeft : Drive::kTurnRight;  // toward the bearing
  }
}

}  // namespace forage::sim
