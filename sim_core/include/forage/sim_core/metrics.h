// What one trial measures (docs/model.md, Metrics of a trial).
#ifndef FORAGE_SIM_CORE_METRICS_H_
#define FORAGE_SIM_CORE_METRICS_H_

#include <cstdint>
#include <vector>

#include "forage/sim_core/config.h"

namespace forage::sim {

// Time one robot spent in each activity, s. Collision time overlaps the
// others: it is the part of travel or search spent avoiding or blocked by
// another robot.
struct RobotMetrics {
  double collision_seconds = 0.0;
  double travel_seconds = 0.0;  // departing + returning
  double search_seconds = 0.0;  // searching
  int32_t deliveries = 0;
  int32_t pickups = 0;
};

struct TrialMetrics {
  int32_t deliveries = 0;  // targets brought to any nest
  int32_t pickups = 0;
  double collision_seconds = 0.0;  // summed over robots
  double travel_seconds = 0.0;     // summed over robots
  double search_seconds = 0.0;     // summed over robots
  std::vector<RobotMetrics> robots;
  std::vector<int32_t> deliveries_per_nest;
  std::vector<int32_t> deliveries_per_minute;  // one entry per started minute
  int32_t robot_count = 0;
  double length_seconds = 0.0;

  // The paper's figures: targets per robot per minute, and the times summed over
  // the swarm divided by (robots x deliveries). NaN when nothing was delivered.
  double ForagingRate() const;
  double CollisionPerRobotPerTarget() const;
  double TravelPerRobotPerTarget() const;
  double SearchPerRobotPerTarget() const;

  // The trial's fitness: the count ModelConstants::fitness_count names
  // (FitnessCountNoun).
  int32_t Fitness(FitnessCount count) const {
    return count == FitnessCount::kPickups ? pickups : deliveries;
  }
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_METRICS_H_
