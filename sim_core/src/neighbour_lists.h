// Per-robot neighbour lists of the fast stepper (fast_stepper.cpp): for robot
// i, every other robot that could come within collision or contact distance
// before the list expires, with its squared distance when the list was built.
// Between rebuilds the fast stepper checks only the listed robots instead of
// scanning the grid. Storage is sized once in Init(); no
// call allocates.
#ifndef FORAGE_SIM_CORE_NEIGHBOUR_LISTS_H_
#define FORAGE_SIM_CORE_NEIGHBOUR_LISTS_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace forage::sim {

class NeighbourLists {
 public:
  // Robots one list can hold; a fuller neighbourhood (in a list from all
  // pairs, after a smaller radius was tried) marks the list as overflowed,
  // and the stepper scans the grid instead until it expires.
  static constexpr int kCapacity = 32;
  // Swarms up to this size build every list from the distances to all robots;
  // larger ones from the robot grid, whose cost does not grow with the swarm.
  static constexpr int kAllPairsMaxRobots = 128;

  void Init(int robots) {
    valid_until_.assign(static_cast<size_t>(robots), 0);
    built_at_.assign(static_cast<size_t>(robots), 0);
    count_.assign(static_cast<size_t>(robots), 0);
    members_.assign(static_cast<size_t>(robots) * kCapacity, -1);
    distance2_.assign(static_cast<size_t>(robots) * kCapacity, 0.0);
    scratch_distance2_.assign(static_cast<size_t>(robots), 0.0);
    scratch_members_.assign(static_cast<size_t>(robots), -1);
    scratch_kept2_.assign(static_cast<size_t>(robots), 0.0);
  }

  // The list of robot i holds for ticks in [built_at(i), valid_until(i)).
  int64_t valid_until(size_t i) const { return valid_until_[i]; }
  int64_t built_at(size_t i) const { return built_at_[i]; }
  bool overflowed(size_t i) const { return count_[i] < 0; }
  int count(size_t i) const { return count_[i]; }
  // Members (in no particular order) and their squared distances at
  // built_at(i), m^2.
  const int32_t* members(size_t i) const { return &members_[i * kCapacity]; }
  const double* distances2(size_t i) const { return &distance2_[i * kCapacity]; }

  // Starts a rebuild of robot i's list at `tick`: empty, and not yet valid.
  void Clear(size_t i, int64_t tick) {
    valid_until_[i] = 0;
    built_at_[i] = tick;
    count_[i] = 0;
  }
  // Adds robot j, sqrt(distance2) away.
  void Add(size_t i, int j, double distance2) {
    const int n = count_[i];
    if (n < 0) return;
    if (n == kCapacity) {
      count_[i] = -1;
      return;
    }
    members_[i * kCapacity + static_cast<size_t>(n)] = j;
    distance2_[i * kCapacity + static_cast<size_t>(n)] = distance2;
    count_[i] = n + 1;
  }
  // Replaces robot i's members by the `count` (<= kCapacity) robots of
  // `members` (with their squared distances), built at `tick`.
  void Assign(size_t i, int64_t tick, const int32_t* members, const double* distance2, int count) {
    Clear(i, tick);
    std::copy(members, members + count, &members_[i * kCapacity]);
    std::copy(distance2, distance2 + count, &distance2_[i * kCapacity]);
    count_[i] = count;
  }
  // Work space of one rebuild, a slot per robot: every robot's squared
  // distance, and the candidate members with theirs.
  double* scratch_distance2() { return scratch_distance2_.data(); }
  int32_t* scratch_members() { return scratch_members_.data(); }
  double* scratch_kept2() { return scratch_kept2_.data(); }

  // The list cannot be used: the stepper scans the grid until it expires.
  void MarkOverflowed(size_t i) { count_[i] = -1; }
  // Ends a rebuild: the list holds for ticks < valid_until.
  void SetValidUntil(size_t i, int64_t valid_until) { valid_until_[i] = valid_until; }

  // Every list expires (a robot was moved by hand).
  void InvalidateAll() { std::fill(valid_until_.begin(), valid_until_.end(), int64_t{0}); }

 private:
  std::vector<int64_t> valid_until_, built_at_;
  std::vector<int32_t> count_;     // members, or -1 once overflowed
  std::vector<int32_t> members_;   // kCapacity slots per robot
  std::vector<double> distance2_;  // squared distance at built_at, per slot
  std::vector<double> scratch_distance2_, scratch_kept2_;
  std::vector<int32_t> scratch_members_;
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_NEIGHBOUR_LISTS_H_
