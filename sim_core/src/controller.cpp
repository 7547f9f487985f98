// The CPFA / MPFA controller's events (docs/model.md, The controller): what a
// robot does when it starts a search, takes a search step, picks up, returns,
// or reaches its nest.
#include "controller.h"

#include <algorithm>
#include <cmath>

namespace forage::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kPi = 3.141592653589793;

int ClosestNest(const WorldState& s, double x, double y) {
  int best = 0;
  double best_d2 = INFINITY;
  for (size_t k = 0; k < s.nests.size(); ++k) {
    const double dx = s.nests[k].x - x, dy = s.nests[k].y - y;
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace

double WrapAngle(double a) {
  while (a > kPi) a -= kTwoPi;
  while (a < -kPi) a += kTwoPi;
  return a;
}

// The next step of the correlated random walk: heading + a turn, search_step
// ahead. A step that would leave the forage range is turned right by the
// avoidance angle until it stays inside (as CPFA-ARGoS turns away from walls).
void NextSearchStep(WorldState& s, int i) {
  const size_t ii = static_cast<size_t>(i);
  const double w = s.genome.usv;
  double turn;
  if (!s.informed[ii]) {
    turn = w * s.rng.Normal();
  } else {
    const double t = s.search_steps[ii]++;
    const double decay = std::exp(-s.genome.risd * t);
    if (s.m.informed_search_rule == InformedSearchRule::kSigmaDecay) {
      turn = (w + (kTwoPi - w) * decay) * s.rng.Normal();
    } else {
      const double g = w * s.rng.Normal();
      turn = WrapAngle(g + (kTwoPi - g) * decay);
    }
  }
  double heading = std::atan2(s.hy[ii], s.hx[ii]) + turn;
  const double limit = s.forage_range;
  double tx = 0.0, ty = 0.0;
  for (int attempt = 0; attempt < 10; ++attempt) {
    tx = s.x[ii] + s.m.search_step * std::cos(heading);
    ty = s.y[ii] + s.m.search_step * std::sin(heading);
    if (std::fabs(tx) <= limit && std::fabs(ty) <= limit) break;
    heading -= s.m.avoidance_turn_extra > 0 ? s.m.avoidance_turn_extra : 0.6544984694978736;
  }
  SetDestination(s, i, tx, ty);
}

void StartSearch(WorldState& s, int i, bool informed) {
  const size_t ii = static_cast<size_t>(i);
  s.mode[ii] = RobotMode::kSearching;
  s.informed[ii] = informed ? 1 : 0;
  s.search_steps[ii] = 0;
  NextSearchStep(s, i);
}

void StartReturn(WorldState& s, int i) {
  const size_t ii = static_cast<size_t>(i);
  s.mode[ii] = RobotMode::kReturning;
  // MPFA: the nest closest to where the robot is now, kept for the whole trip.
  const int nest = ClosestNest(s, s.x[ii], s.y[ii]);
  s.return_nest[ii] = nest;
  const Point c = s.nests[static_cast<size_t>(nest)];
  SetDestination(s, i, c.x, c.y);
}

void PickUp(WorldState& s, int i, int target) {
  const size_t ii = static_cast<size_t>(i);
  s.targets.Remove(target);
  s.carrying[ii] = 1;
  ++s.pickups[ii];
  // k counts the targets still on the ground near the robot, plus the one it holds.
  s.density_k[ii] = s.targets.CountWithin(s.x[ii], s.y[ii], s.m.density_radius) + 1;
  s.fid_x[ii] = s.x[ii];
  s.fid_y[ii] = s.y[ii];
  StartReturn(s, i);
}

// The nest decision (docs/model.md, The controller), on every arrival.
void ArriveAtNest(WorldState& s, int i) { ArriveAtNest(s, i, s.now()); }

void ArriveAtNest(WorldState& s, int i, double pheromone_now) {
  ArriveAtNest(s, i, pheromone_now, pheromone_now);
}

void ArriveAtNest(WorldState& s, int i, double pheromone_now, double lay_time) {
  const size_t ii = static_cast<size_t>(i);
  const int nest = s.return_nest[ii];
  const bool delivered = s.carrying[ii] != 0;
  if (delivered) {
    s.carrying[ii] = 0;
    ++s.deliveries[ii];
    ++s.deliveries_per_nest[static_cast<size_t>(nest)];
    const size_t minute = static_cast<size_t>(s.tick / s.ticks_per_minute);
    if (minute < s.deliveries_per_minute.size()) ++s.deliveries_per_minute[minute];
  }
  const double r1 = s.rng.Uniform();
  const double r2 = s.rng.Uniform();
  const double now = pheromone_now;
  if (delivered && PoissonCdf(s.density_k[ii], s.genome.rlp) > r1) {
    s.pheromones.Lay(nest, Point{s.fid_x[ii], s.fid_y[ii]}, lay_time);
  }
  s.mode[ii] = RobotMode::kDeparting;
  if (delivered && PoissonCdf(s.density_k[ii], s.genome.rsf) > r2) {
    s.informed[ii] = 1;
    SetDestination(s, i, s.fid_x[ii], s.fid_y[ii]);
    return;
  }
  s.pheromones.Expire(now);
  if (!s.pheromones.Empty(nest)) {
    const Point p = s.pheromones.Pick(nest, now, s.rng.Uniform());
    s.informed[ii] = 1;
    SetDestination(s, i, p.x, p.y);
    return;
  }
  s.informed[ii] = 0;
  SetBorderDestination(s, i);
}

void SetDestination(WorldState& s, int i, double x, double y) {
  const size_t ii = static_cast<size_t>(i);
  const double limit = std::min(s.forage_range, s.body_limit);
  s.dest_x[ii] = std::clamp(x, -limit, limit);
  s.dest_y[ii] = std::clamp(y, -limit, limit);
  s.driving[ii] = 0;
}

void SetBorderDestination(WorldState& s, int i) {
  const double r = s.forage_range;
  const uint32_t side = s.rng.Below(4);
  const double along = s.rng.Uniform(-r, r);
  switch (side) {
    case 0:
      SetDestination(s, i, r, along);
      break;
    case 1:
      SetDestination(s, i, -r, along);
      break;
    case 2:
      SetDestination(s, i, along, r);
      break;
    default:
      SetDestination(s, i, along, -r);
      break;
  }
}

}  // namespace forage::sim
