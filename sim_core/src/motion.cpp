// Kinematic motion of one robot (SPEC §2, §3): turn in place toward the
// destination, drive straight, and the collision-avoidance manoeuvre. Bodies
// never interpenetrate: a move that would bring two centres closer than
// 2 x radius is not made.
#include <cmath>

#include "world_state.h"

namespace forage::sim {

namespace {

enum class MoveOutcome : uint8_t { kMoved, kBlockedByRobot, kBlockedByWall };

// Rotates robot i's heading by `angle` (+ = counter-clockwise). A full turn
// step uses the precomputed sine and cosine.
void RotateBy(WorldState& s, size_t i, double angle) {
  double c, sn;
  if (std::fabs(angle) == s.turn_step) {
    c = s.cos_turn;
    sn = angle > 0 ? s.sin_turn : -s.sin_turn;
  } else {
    c = std::cos(angle);
    sn = std::sin(angle);
  }
  const double hx = s.hx[i], hy = s.hy[i];
  s.hx[i] = c * hx - sn * hy;
  s.hy[i] = sn * hx + c * hy;
}

// The nearest other robot within collision_distance inside the front sector;
// returns its index and its bearing (rad, + = on the left), or -1.
int DetectFront(const WorldState& s, size_t i, double* bearing) {
  int best = -1;
  double best_d2 = s.collision_d2;
  const double xi = s.x[i], yi = s.y[i], hx = s.hx[i], hy = s.hy[i];
  s.grid.ForEachNear(xi, yi, [&](int j) {
    if (static_cast<size_t>(j) == i) return;
    const double rx = s.x[static_cast<size_t>(j)] - xi, ry = s.y[static_cast<size_t>(j)] - yi;
    const double d2 = rx * rx + ry * ry;
    if (d2 >= best_d2 && !(d2 == best_d2 && j < best)) return;
    const double ahead = hx * rx + hy * ry;
    if (ahead < std::sqrt(d2) * s.cos_sector) return;  // outside the front sector
    best = j;
    best_d2 = d2;
  });
  if (best >= 0) {
    const double rx = s.x[static_cast<size_t>(best)] - xi, ry = s.y[static_cast<size_t>(best)] - yi;
    *bearing = std::atan2(hx * ry - hy * rx, hx * rx + hy * ry);
  }
  return best;
}

// Starts the manoeuvre: turn away from a robot at `bearing` by
// extra + |bearing| (right when it is on the left or dead ahead), then run
// straight avoidance_forward.
void StartAvoidance(WorldState& s, size_t i, double bearing) {
  const double amount = s.m.avoidance_turn_extra + std::fabs(bearing);
  s.avoid_turn[i] = bearing >= 0 ? -amount : amount;
  s.avoid_forward[i] = s.m.avoidance_forward;
  s.avoid[i] = Avoid::kTurning;
  s.driving[i] = 0;
}

// Moves robot i `distance` along its heading unless that would take its body
// through a wall or closer than 2 x radius to another robot.
MoveOutcome TryForward(WorldState& s, size_t i, double distance, int* blocker) {
  const double nx = s.x[i] + s.hx[i] * distance;
  const double ny = s.y[i] + s.hy[i] * distance;
  if (std::fabs(nx) > s.body_limit || std::fabs(ny) > s.body_limit) {
    return MoveOutcome::kBlockedByWall;
  }
  int hit = -1;
  s.grid.ForEachNear(nx, ny, [&](int j) {
    if (hit >= 0 || static_cast<size_t>(j) == i) return;
    const double dx = s.x[static_cast<size_t>(j)] - nx, dy = s.y[static_cast<size_t>(j)] - ny;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= s.contact_d2) return;
    // A pair already closer than contact (only possible through a test hook)
    // may still move apart.
    const double ox = s.x[static_cast<size_t>(j)] - s.x[i];
    const double oy = s.y[static_cast<size_t>(j)] - s.y[i];
    if (d2 < ox * ox + oy * oy) hit = j;
  });
  if (hit >= 0) {
    *blocker = hit;
    return MoveOutcome::kBlockedByRobot;
  }
  s.x[i] = nx;
  s.y[i] = ny;
  s.grid.Update(static_cast<int>(i), nx, ny);
  return MoveOutcome::kMoved;
}

double BearingTo(const WorldState& s, size_t i, size_t j) {
  const double rx = s.x[j] - s.x[i], ry = s.y[j] - s.y[i];
  return std::atan2(s.hx[i] * ry - s.hy[i] * rx, s.hx[i] * rx + s.hy[i] * ry);
}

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

// Ends the manoeuvre. A searching robot does not go back for the step it was
// pushed off: its next step starts from where it is, with its new heading
// (as in B, whose avoidance replaces the step). Travelling robots resume their
// trip to the same destination.
void EndAvoidance(WorldState& s, size_t i) {
  s.avoid[i] = Avoid::kNone;
  if (s.mode[i] == RobotMode::kSearching) {
    s.dest_x[i] = s.x[i];
    s.dest_y[i] = s.y[i];
  }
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

}  // namespace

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
    const double error = std::atan2(s.hx[i] * dy - s.hy[i] * dx, s.hx[i] * dx + s.hy[i] * dy);
    if (std::fabs(error) > s.m.heading_tolerance) {
      RotateBy(s, i,
               std::fabs(error) <= s.turn_step ? error : (error > 0 ? s.turn_step : -s.turn_step));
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

}  // namespace forage::sim
