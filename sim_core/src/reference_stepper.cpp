// The reference stepper: the straightforward model of motion and collision
// avoidance (docs/model.md), with a front-sector scan and a contact check on
// every move and the heading error by atan2 on every turning tick. The fast
// stepper (fast_stepper.cpp) must reproduce it bit for bit; tests compare the
// two tick by tick.
#include <cmath>

#include "controller.h"
#include "motion.h"

namespace forage::sim {

namespace {

// One forward move; a robot in the way starts (or restarts) the avoidance
// manoeuvre and the tick counts as collision time.
MoveOutcome Forward(WorldState& s, size_t i, double distance) {
  int blocker = -1;
  const MoveOutcome outcome = TryForward(s, i, distance, &blocker);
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
  if (DetectFront(s, i, &bearing) >= 0) {
    StartAvoidance(s, i, bearing);
    return;
  }
  const double step = std::fmin(s.step_length, s.avoid_forward[i]);
  switch (Forward(s, i, step)) {
    case MoveOutcome::kMoved:
      s.avoid_forward[i] -= step;
      if (s.avoid_forward[i] <= 1e-12) EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByWall:  // a wall ends the run; wall time is not collision time
      EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByRobot:
      break;
  }
}

void MoveRobot(WorldState& s, int robot) {
  const size_t i = static_cast<size_t>(robot);
  if (s.avoid[i] != Avoid::kNone) {
    ContinueAvoidance(s, i);
    return;
  }
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  const double d2 = dx * dx + dy * dy;
  if (!s.driving[i]) {
    if (d2 <= s.m.arrival_tolerance * s.m.arrival_tolerance) return;  // arrived: idle
    const double error = HeadingError(s, i, dx, dy);
    if (std::fabs(error) > s.m.heading_tolerance) {
      TurnToward(s, i, error);
      return;
    }
    s.driving[i] = 1;
  }
  double bearing = 0.0;
  if (DetectFront(s, i, &bearing) >= 0) {
    ++s.collision_ticks[i];
    StartAvoidance(s, i, bearing);
    return;
  }
  const double dist = std::sqrt(d2);
  if (dist <= 0.0) {
    s.driving[i] = 0;
    return;
  }
  // Straight run: aim exactly at the destination (the heading error is within
  // the tolerance here) and stop on it when it is less than a tick away.
  if (dist > 1e-6) {  // a vanishing residue has no direction worth aiming along
    s.hx[i] = dx / dist;
    s.hy[i] = dy / dist;
  }
  const bool lands = dist <= s.step_length + 1e-9;  // rounding residue is no extra tick
  switch (Forward(s, i, lands ? dist : s.step_length)) {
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

}  // namespace

void ReferenceStep(WorldState& s) {
  StepWorld(
      s, [&s](int i, bool decide, bool scan) { ControlRobot(s, i, decide, scan); },
      [&s](int i) { MoveRobot(s, i); });
}

}  // namespace forage::sim
