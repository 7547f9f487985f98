// The targets still on the ground, hashed on a uniform grid for the two
// queries of the tick loop: the nearest target within the detection radius,
// and how many lie within the density radius. Removal is O(1).
#ifndef FORAGE_SIM_CORE_TARGET_FIELD_H_
#define FORAGE_SIM_CORE_TARGET_FIELD_H_

#include <cstdint>
#include <vector>

#include "forage/sim_core/config.h"

namespace forage::sim {

class TargetField {
 public:
  // Allocates everything; later calls never allocate. `half_extent` bounds
  // every target coordinate; `cell` is the grid cell side, m.
  void Build(const std::vector<Point>& targets, double half_extent, double cell);

  // Index of the live target nearest to (x, y) with distance <= radius, or -1.
  // Ties go to the lower index, so the answer never depends on storage order.
  int NearestWithin(double x, double y, double radius) const;
  // The lowest index among the live targets with distance <= radius, or -1.
  int FirstWithin(double x, double y, double radius) const;
  // Live targets with distance <= radius of (x, y).
  int CountWithin(double x, double y, double radius) const;
  // REQUIRES: `target` is live.
  void Remove(int target);

  int live_count() const { return live_; }
  bool live(int target) const { return slot_of_[static_cast<size_t>(target)] >= 0; }
  Point position(int target) const { return positions_[static_cast<size_t>(target)]; }
  int size() const { return static_cast<int>(positions_.size()); }

 private:
  int CellCoord(double v) const;
  template <typename Visit>
  void ForEachNear(double x, double y, double radius, Visit&& visit) const;

  double origin_ = 0.0, cell_ = 1.0;
  int dim_ = 1;
  int live_ = 0;
  std::vector<Point> positions_;  // by target index
  std::vector<int> slot_of_;      // target -> slot, -1 once removed
  std::vector<int> cell_begin_;   // cell -> first slot
  std::vector<int> cell_live_;    // cell -> live targets (slots cell_begin_ .. + live)
  std::vector<int> slot_target_;  // slot -> target
  std::vector<double> slot_x_, slot_y_;
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_TARGET_FIELD_H_
