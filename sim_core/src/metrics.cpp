#include "forage/sim_core/metrics.h"

#include <limits>

namespace forage::sim {

namespace {
double PerRobotPerTarget(double total, int32_t robots, int32_t deliveries) {
  if (robots <= 0 || deliveries <= 0) return std::numeric_limits<double>::quiet_NaN();
  return total / robots / deliveries;
}
}  // namespace

double TrialMetrics::ForagingRate() const {
  if (robot_count <= 0 || length_seconds <= 0) return std::numeric_limits<double>::quiet_NaN();
  return deliveries / static_cast<double>(robot_count) / (length_seconds / 60.0);
}

double TrialMetrics::CollisionPerRobotPerTarget() const {
  return PerRobotPerTarget(collision_seconds, robot_count, deliveries);
}
double TrialMetrics::TravelPerRobotPerTarget() const {
  return PerRobotPerTarget(travel_seconds, robot_count, deliveries);
}
double TrialMetrics::SearchPerRobotPerTarget() const {
  return PerRobotPerTarget(search_seconds, robot_count, deliveries);
}

}  // namespace forage::sim
