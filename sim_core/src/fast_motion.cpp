// The fast stepper's motion phase: the reference model (reference_motion.cpp)
// with the work that cannot change anything left out.
//
// 1. Neighbour scans. Every move is at most closing_per_tick / 2 long, so two
//    robots at distance D can be no closer than D - k x closing_per_tick after
//    k ticks. Each real scan measures a lower bound on the distance to every
//    other robot (the nearest robot of the 3 x 3 cells visited, or the radius
//    those cells cover); while that bound proves that no robot can be within
//    collision_distance, or within contact distance of the next move, the
//    front-sector scan and the contact check are skipped: they would find
//    nothing.
// 2. Heading tests. Turning toward a destination needs atan2 only to compare
//    the heading error with the tolerance and the turn step; the same
//    comparison is made on the squared sine (cross and dot products) with a
//    relative margin, and atan2 is called only when the cheap test cannot be
//    sure, or the exact angle is needed (the last, partial turn step).
// What is computed is computed by the same expressions as in the reference,
// so the results are identical bit for bit (tests/sim_core/golden_test.cpp,
// fast_path_test.cpp).
#include <cmath>

#include "motion.h"

namespace forage::sim {

namespace {

enum class HeadingCall : uint8_t { kAligned, kTurnLeft, kTurnRight, kUnsure };

// Classifies the heading error atan2(c, d) toward (dx, dy): within the
// tolerance, a full turn step left or right, or too close to call.
HeadingCall ClassifyHeading(const WorldState& s, size_t i, double dx, double dy) {
  const double c = s.hx[i] * dy - s.hy[i] * dx;  // |h||v| sin(error)
  const double d = s.hx[i] * dx + s.hy[i] * dy;  // |h||v| cos(error)
  if (d > 0) {
    const double c2 = c * c;
    const double r2 = c2 + d * d;
    if (c2 < r2 * s.sin2_aligned) return HeadingCall::kAligned;
    if (s.sin2_full_turn >= 0 && c2 > r2 * s.sin2_full_turn) {
      return c > 0 ? HeadingCall::kTurnLeft : HeadingCall::kTurnRight;
    }
    return HeadingCall::kUnsure;
  }
  // |error| > pi/2, beyond any threshold the cheap test is used for.
  if (d < 0 && c != 0 && s.sin2_full_turn >= 0) {
    return c > 0 ? HeadingCall::kTurnLeft : HeadingCall::kTurnRight;
  }
  return HeadingCall::kUnsure;
}

// The reference front scan (DetectFront), which in the same pass bounds the
// distance to every other robot and so sets clear_until[i]. Sets
// *contact_possible when a robot may be within contact distance of this
// tick's move.
int ScanFront(WorldState& s, size_t i, double* bearing, bool* contact_possible) {
  int best = -1;
  double best_d2 = s.collision_d2;
  double nearest_d2 = INFINITY;
  const double xi = s.x[i], yi = s.y[i], hx = s.hx[i], hy = s.hy[i];
  s.grid.ForEachNear(xi, yi, [&](int j) {
    if (static_cast<size_t>(j) == i) return;
    const double rx = s.x[static_cast<size_t>(j)] - xi, ry = s.y[static_cast<size_t>(j)] - yi;
    const double d2 = rx * rx + ry * ry;
    if (d2 < nearest_d2) nearest_d2 = d2;
    if (d2 >= best_d2 && !(d2 == best_d2 && j < best)) return;
    const double ahead = hx * rx + hy * ry;
    if (ahead < std::sqrt(d2) * s.cos_sector) return;  // outside the front sector
    best = j;
    best_d2 = d2;
  });
  const double nearest = std::sqrt(nearest_d2);
  if (nearest < s.clear_distance) {
    *contact_possible = !(nearest >= s.contact_clear_distance);
  } else {
    const double coverage = s.grid.CoverageRadius(xi, yi);
    const double reach = nearest < coverage ? nearest : coverage;
    *contact_possible = !(reach >= s.contact_clear_distance);
    const double spare = reach - s.clear_distance;
    if (spare >= 0) {
      const double ticks = std::floor(spare / s.closing_per_tick);
      s.clear_until[i] = ticks >= static_cast<double>(s.total_ticks)
                             ? s.total_ticks + 1
                             : s.tick + 1 + static_cast<int64_t>(ticks);
    }
  }
  if (best >= 0) *bearing = BearingTo(s, i, static_cast<size_t>(best));
  return best;
}

// The front scan when the bound does not already rule it out; returns the
// robot in front (or -1) like DetectFront.
int FrontRobot(WorldState& s, size_t i, double* bearing, bool* contact_possible) {
  if (s.tick < s.clear_until[i]) {
    *contact_possible = false;
    return -1;
  }
  return ScanFront(s, i, bearing, contact_possible);
}

MoveOutcome Forward(WorldState& s, size_t i, double distance, bool contact_possible) {
  int blocker = -1;
  const MoveOutcome outcome = TryForward(s, i, distance, contact_possible, &blocker);
  if (outcome == MoveOutcome::kBlockedByRobot) {
    StartAvoidance(s, i, BearingTo(s, i, static_cast<size_t>(blocker)));
  }
  return outcome;
}

void ContinueAvoidance(WorldState& s, size_t i) {
  ++s.collision_ticks[i];
  if (s.avoid[i] == Avoid::kTurning) {
    const double left = s.avoid_turn[i];
    const double step =
        std::fabs(left) <= s.turn_step ? left : (left > 0 ? s.turn_step : -s.turn_step);
    RotateBy(s, i, step);
    s.avoid_turn[i] = left - step;
    if (s.avoid_turn[i] == 0.0) {
      if (s.avoid_forward[i] > 0) {
        s.avoid[i] = Avoid::kForward;
      } else {
        EndAvoidance(s, i);
      }
    }
    return;
  }
  double bearing = 0.0;
  bool contact_possible = true;
  if (FrontRobot(s, i, &bearing, &contact_possible) >= 0) {
    StartAvoidance(s, i, bearing);
    return;
  }
  const double step = std::fmin(s.step_length, s.avoid_forward[i]);
  switch (Forward(s, i, step, contact_possible)) {
    case MoveOutcome::kMoved:
      s.avoid_forward[i] -= step;
      if (s.avoid_forward[i] <= 1e-12) EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByWall:
      EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByRobot:
      break;
  }
}

}  // namespace

void FastMoveRobot(WorldState& s, int robot) {
  const size_t i = static_cast<size_t>(robot);
  if (s.avoid[i] != Avoid::kNone) {
    ContinueAvoidance(s, i);
    return;
  }
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  const double d2 = dx * dx + dy * dy;
  if (!s.driving[i]) {
    if (d2 <= s.arrival_d2) return;  // arrived: idle
    switch (ClassifyHeading(s, i, dx, dy)) {
      case HeadingCall::kTurnLeft:
        RotateBy(s, i, s.turn_step);
        return;
      case HeadingCall::kTurnRight:
        RotateBy(s, i, -s.turn_step);
        return;
      case HeadingCall::kAligned:
        break;
      case HeadingCall::kUnsure: {
        const double error = HeadingError(s, i, dx, dy);
        if (std::fabs(error) > s.m.heading_tolerance) {
          TurnToward(s, i, error);
          return;
        }
        break;
      }
    }
    s.driving[i] = 1;
  }
  double bearing = 0.0;
  bool contact_possible = true;
  if (FrontRobot(s, i, &bearing, &contact_possible) >= 0) {
    ++s.collision_ticks[i];
    StartAvoidance(s, i, bearing);
    return;
  }
  const double dist = std::sqrt(d2);
  if (dist <= 0.0) {
    s.driving[i] = 0;
    return;
  }
  if (dist > 1e-6) {
    s.hx[i] = dx / dist;
    s.hy[i] = dy / dist;
  }
  const bool lands = dist <= s.step_length + 1e-9;
  switch (Forward(s, i, lands ? dist : s.step_length, contact_possible)) {
    case MoveOutcome::kMoved:
      if (lands) s.driving[i] = 0;
      break;
    case MoveOutcome::kBlockedByRobot:
      ++s.collision_ticks[i];
      break;
    case MoveOutcome::kBlockedByWall:
      s.driving[i] = 0;
      break;
  }
}

}  // namespace forage::sim
