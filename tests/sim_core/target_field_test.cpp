// The target field's queries (target_field.h): nearest and first-placed
// target in range, and counts, as targets are removed.
#include "target_field.h"

#include <catch2/catch.hpp>
#include <vector>

namespace forage::sim {
namespace {

// Targets 0..3 on a line at x = 0.10, 0.02, 0.05, 0.30 (index = placement order).
TargetField LineOfTargets() {
  TargetField field;
  field.Build({{0.10, 0.0}, {0.02, 0.0}, {0.05, 0.0}, {0.30, 0.0}}, 1.0, 0.25);
  return field;
}

TEST_CASE("NearestWithin takes the closest target in range, FirstWithin the first placed",
          "[sim_core][targets]") {
  const TargetField field = LineOfTargets();
  CHECK(field.NearestWithin(0.0, 0.0, 0.13) == 1);
  CHECK(field.FirstWithin(0.0, 0.0, 0.13) == 0);
  // Out of range of target 0, the first placed in range is 1.
  CHECK(field.FirstWithin(0.0, 0.0, 0.06) == 1);
  CHECK(field.FirstWithin(0.3, 0.3, 0.1) == -1);
  CHECK(field.NearestWithin(0.3, 0.3, 0.1) == -1);
  // A target exactly at the radius counts for both.
  CHECK(field.FirstWithin(0.30, 0.25, 0.25) == 3);
  CHECK(field.NearestWithin(0.30, 0.25, 0.25) == 3);
}

TEST_CASE("removed targets leave both queries and the count", "[sim_core][targets]") {
  TargetField field = LineOfTargets();
  REQUIRE(field.CountWithin(0.0, 0.0, 0.13) == 3);
  field.Remove(0);
  CHECK(field.FirstWithin(0.0, 0.0, 0.13) == 1);
  field.Remove(1);
  CHECK(field.FirstWithin(0.0, 0.0, 0.13) == 2);
  CHECK(field.NearestWithin(0.0, 0.0, 0.13) == 2);
  CHECK(field.CountWithin(0.0, 0.0, 0.13) == 1);
  field.Remove(2);
  CHECK(field.FirstWithin(0.0, 0.0, 0.13) == -1);
  CHECK(field.live_count() == 1);
}

// Across cells: the first placed target lies in a grid cell the scan visits
// after the cell of a later-placed one.
TEST_CASE("FirstWithin compares placement order across grid cells", "[sim_core][targets]") {
  TargetField field;
  field.Build({{0.55, 0.55}, {0.45, 0.45}, {0.52, 0.5}}, 1.0, 0.1);
  CHECK(field.FirstWithin(0.5, 0.5, 0.1) == 0);
  CHECK(field.NearestWithin(0.5, 0.5, 0.1) == 2);
}

}  // namespace
}  // namespace forage::sim
