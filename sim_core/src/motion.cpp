// Motion primitives shared by the reference and the fast stepper (motion.h).
#include "motion.h"

#include <cmath>

namespace forage::sim {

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
  if (best >= 0) *bearing = BearingTo(s, i, static_cast<size_t>(best));
  return best;
}

void StartAvoidance(WorldState& s, size_t i, double bearing) {
  const double amount = s.m.avoidance_turn_extra + std::fabs(bearing);
  s.avoid_turn[i] = bearing >= 0 ? -amount : amount;
  s.avoid_forward[i] = s.m.avoidance_forward;
  s.avoid[i] = Avoid::kTurning;
  s.driving[i] = 0;
}

void EndAvoidance(WorldState& s, size_t i) {
  s.avoid[i] = Avoid::kNone;
  if (s.mode[i] == RobotMode::kSearching) {
    s.dest_x[i] = s.x[i];
    s.dest_y[i] = s.y[i];
  }
}

int FindBlocker(const WorldState& s, size_t i, double nx, double ny) {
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
  return hit;
}

MoveOutcome TryForward(WorldState& s, size_t i, double distance, int* blocker) {
  const double nx = s.x[i] + s.hx[i] * distance;
  const double ny = s.y[i] + s.hy[i] * distance;
  if (std::fabs(nx) > s.body_limit || std::fabs(ny) > s.body_limit) {
    return MoveOutcome::kBlockedByWall;
  }
  const int hit = FindBlocker(s, i, nx, ny);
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

double HeadingError(const WorldState& s, size_t i, double dx, double dy) {
  return std::atan2(s.hx[i] * dy - s.hy[i] * dx, s.hx[i] * dx + s.hy[i] * dy);
}

void TurnToward(WorldState& s, size_t i, double error) {
  RotateBy(s, i,
           std::fabs(error) <= s.turn_step ? error : (error > 0 ? s.turn_step : -s.turn_step));
}

}  // namespace forage::sim
