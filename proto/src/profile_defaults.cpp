// The constants of each model profile (profile_defaults.h).
#include "forage/proto/profile_defaults.h"

#include <google/protobuf/text_format.h>

#include <stdexcept>
#include <utility>

namespace forage::proto {

namespace {

// Facts of each reference code, with their sources in docs/fidelity.md.
constexpr const char* kCpfaArgos = R"pb(
  cpfa_nest_radius: 0.25  # hard-coded in CPFA-ARGoS's loop functions
  walls: false            # its example experiment has none
  start_layout: GRID
  pheromone_stamp: 1         # it stamps a waypoint with the tick / ticks per second
  pheromone_refresh: 0.5     # it decays weights every ticks per second / 2 ticks
  pickup_first_placed: true  # it takes the first target of its list within range
)pb";

// Shared by the paper's MPFA and CPFA (iAnt-ARGoS).
#define FORAGE_IANT_COMMON                                                     \
  "forward_speed: 0.16 "                   /* 16 cm/s */                       \
  "turn_wheel_speed: 0.133 "               /* RobotRotationSpeed 13.3 cm/s */  \
  "heading_tolerance: 0.2617993877991494 " /* AngleToleranceInDegrees 15 */    \
  "collision_half_angle: 0.2617993877991494 "                                  \
  "arrival_tolerance: 0.1 " /* 0.01 compared with a squared distance */        \
  "scan_interval: 0.5 "                                                        \
  "search_step: 0.175 "                                                        \
  "detection_radius: 0.06 " /* FoodRadius 0.02 + 0.04 */                       \
  "density_radius: 0.12 "                                                      \
  "target_radius: 0.02 "                                                       \
  "forage_margin: 0.04 " /* 2 x FoodRadius */                                  \
  "cpfa_nest_radius: 0.5 mpfa_nest_radius: 0.25 "                              \
  "avoid_outer_wheel: 0.133 "                                                  \
  "pickup_pause: 4 "                                                           \
  "walls: true wall_inset: 0.05 "                                              \
  "start_layout: UNIFORM_BOX "                                                 \
  "pickup_first_placed: true " /* the first of its target list within reach */ \
  "fitness_count: PICKUPS "    /* it scores a trial by the targets picked up */

constexpr const char* kIantMpfa = FORAGE_IANT_COMMON
    "decision_interval: 5 "  // PSS / PRN every 80 ticks
    "informed_search_rule: ANGLE_DECAY "
    "avoid_inner_wheel: 0.0665 "  // a forward arc
    "straight_run_min: 0 straight_run_max: 1 "
    "pheromone_clock: 5 "
    "start_box_width: 1 start_box_height: 2 ";

constexpr const char* kIantCpfa = FORAGE_IANT_COMMON
    "decision_interval: 0.0625 "  // PSS / PRN every tick
    "informed_search_rule: DETERMINISTIC_DECAY "
    "avoid_inner_wheel: 0 "  // a pivot on the inner wheel
    "straight_run_min: 2 straight_run_max: 2 "
    "pheromone_clock: 1 "
    "start_box_width: 2 start_box_height: 2 ";

#undef FORAGE_IANT_COMMON

}  // namespace

std::string ProfileDefaultsText(pb::ModelProfile profile) {
  switch (profile) {
    case pb::SPEC:
      return "";
    case pb::CPFA_ARGOS:
      return kCpfaArgos;
    case pb::IANT_ARGOS_MPFA:
      return kIantMpfa;
    case pb::IANT_ARGOS_CPFA:
      return kIantCpfa;
  }
  return "";
}

void ApplyProfileDefaults(pb::ModelConstants* model) {
  const std::string text = ProfileDefaultsText(model->profile());
  if (text.empty()) return;
  pb::ModelConstants defaults;
  if (!google::protobuf::TextFormat::ParseFromString(text, &defaults)) {
    throw std::logic_error("profile defaults do not parse: " + text);  // a bug, caught by tests
  }
  // The config's fields overwrite the profile's; the profile's others stay.
  defaults.MergeFrom(*model);
  *model = std::move(defaults);
}

}  // namespace forage::proto
