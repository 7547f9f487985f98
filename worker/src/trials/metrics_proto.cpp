#include "forage/worker/trials/metrics_proto.h"

namespace forage::worker {

void ToProto(const sim::TrialMetrics& m, uint64_t seed, pb::TrialMetrics* out) {
  out->Clear();
  out->set_deliveries(m.deliveries);
  out->set_pickups(m.pickups);
  out->set_collision_seconds(m.collision_seconds);
  out->set_travel_seconds(m.travel_seconds);
  out->set_search_seconds(m.search_seconds);
  for (const sim::RobotMetrics& r : m.robots) {
    pb::RobotMetrics* robot = out->add_robots();
    robot->set_collision_seconds(r.collision_seconds);
    robot->set_travel_seconds(r.travel_seconds);
    robot->set_search_seconds(r.search_seconds);
    robot->set_deliveries(r.deliveries);
    robot->set_pickups(r.pickups);
  }
  for (int32_t d : m.deliveries_per_nest) out->add_deliveries_per_nest(d);
  for (int32_t d : m.deliveries_per_minute) out->add_deliveries_per_minute(d);
  out->set_robot_count(m.robot_count);
  out->set_length_seconds(m.length_seconds);
  out->set_seed(seed);
}

}  // namespace forage::worker
