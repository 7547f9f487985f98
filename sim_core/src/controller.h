// The CPFA / MPFA controller of one robot (docs/model.md, The controller).
// ControlRobot() is the per-tick part, inline so that both steppers' tick loops
// inline it; the events it triggers (controller.cpp) are rare and out of line.
#ifndef FORAGE_SIM_CORE_CONTROLLER_H_
#define FORAGE_SIM_CORE_CONTROLLER_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// An angle wrapped into [-pi, pi] by whole turns, as the ARGoS codes bound a
// search turn (their GetBound).
double WrapAngle(double a);

// Events. Each changes the robot's mode and destination (and may draw from
// the trial's random stream, in the order written).
void StartSearch(WorldState& s, int i, bool informed);
// The next step of the correlated random walk: heading + a turn, search_step
// ahead, turned right by the avoidance angle until it stays in the forage range.
void NextSearchStep(WorldState& s, int i);
// To the nest closest to where the robot is now (MPFA), kept for the trip.
void StartReturn(WorldState& s, int i);
void PickUp(WorldState& s, int i, int target);
// The decision at the nest, on every arrival (docs/model.md, The controller).
void ArriveAtNest(WorldState& s, int i);
// The same with the pheromone clock read as `pheromone_now` (s, or the
// profile's pheromone time unit; docs/fidelity.md).
void ArriveAtNest(WorldState& s, int i, double pheromone_now);
// The same with a new waypoint laid at `lay_time` rather than at `pheromone_now`.
void ArriveAtNest(WorldState& s, int i, double pheromone_now, double lay_time);

// Arrived = idle at the destination: no avoidance under way, no straight run
// under way, and within the arrival tolerance.
inline bool Arrived(const WorldState& s, size_t i) {
  if (s.avoid[i] != Avoid::kNone || s.driving[i]) return false;
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  return dx * dx + dy * dy <= s.m.arrival_tolerance * s.m.arrival_tolerance;
}

// The target robot i would pick up now, or -1: the nearest within
// detection_radius, or with model.pickup_first_placed the first placed of
// those (the ARGoS codes walk their target list in placement order).
inline int TargetInReach(const WorldState& s, size_t i) {
  return s.m.pickup_first_placed ? s.targets.FirstWithin(s.x[i], s.y[i], s.m.detection_radius)
                                 : s.targets.NearestWithin(s.x[i], s.y[i], s.m.detection_radius);
}

// The controller phase of robot i in one tick: arrivals, decisions (on
// decision ticks), target scans (on scan ticks), pickups, the nest decision.
inline void ControlRobot(WorldState& s, int i, bool decide, bool scan) {
  const size_t ii = static_cast<size_t>(i);
  switch (s.mode[ii]) {
    case RobotMode::kDeparting:
      if (s.informed[ii]) {
        if (Arrived(s, ii)) StartSearch(s, i, /*informed=*/true);
      } else if (decide && s.rng.Uniform() < s.genome.pss) {
        StartSearch(s, i, /*informed=*/false);
      } else if (Arrived(s, ii)) {
        SetBorderDestination(s, i);
      }
      break;
    case RobotMode::kSearching: {
      if (scan) {
        const int target = TargetInReach(s, ii);
        if (target >= 0) {
          PickUp(s, i, target);
          break;
        }
      }
      if (decide && s.rng.Uniform() < s.genome.prn) {
        StartReturn(s, i);  // give up: the fidelity site is forgotten (never used empty-handed)
        break;
      }
      if (Arrived(s, ii)) NextSearchStep(s, i);
      break;
    }
    case RobotMode::kReturning: {
      const Point c = s.nests[static_cast<size_t>(s.return_nest[ii])];
      const double dx = s.x[ii] - c.x, dy = s.y[ii] - c.y;
      if (dx * dx + dy * dy <= s.nest_radius2) ArriveAtNest(s, i);
      break;
    }
  }
}

// Counts one tick of robot i as search time or travel time, by its mode;
// every stepper's tick ends each robot's turn with it.
inline void CountModeTick(WorldState& s, size_t i) {
  // Added without a branch (as integers; a conditional expression here
  // compiles to one): modes differ from robot to robot.
  const int64_t searching = static_cast<int64_t>(s.mode[i] == RobotMode::kSearching);
  s.search_ticks[i] += searching;
  s.travel_ticks[i] += 1 - searching;
}

// Whether robot i's centre lies strictly inside the nest it returns to (the
// ARGoS codes' test; SPEC's ControlRobot counts the rim as inside).
inline bool StrictlyInReturnNest(const WorldState& s, size_t i) {
  const Point c = s.nests[static_cast<size_t>(s.return_nest[i])];
  const double dx = s.x[i] - c.x, dy = s.y[i] - c.y;
  return dx * dx + dy * dy < s.nest_radius2;
}

// The tick order, written once for both steppers: per robot in index order,
// the controller (`control_robot(i, decide, scan)`, which must do what
// ControlRobot does) and then `move_robot(i)` (motion), then its time
// counters; then pheromone expiry (on decision ticks); then the clock.
template <typename ControlRobotFn, typename MoveRobotFn>
inline void StepWorld(WorldState& s, ControlRobotFn&& control_robot, MoveRobotFn&& move_robot) {
  const bool decide = s.tick % s.decision_ticks == 0;
  const bool scan = s.tick % s.scan_ticks == 0;
  for (int i = 0; i < s.n; ++i) {
    const size_t ii = static_cast<size_t>(i);
    if (s.frozen[ii]) continue;
    control_robot(i, decide, scan);
    move_robot(i);
    CountModeTick(s, ii);
  }
  if (decide) s.pheromones.Expire(s.now());
  ++s.tick;
}

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_CONTROLLER_H_
