#include "target_field.h"

#include <algorithm>
#include <cmath>

namespace forage::sim {

int TargetField::CellCoord(double v) const {
  return std::clamp(static_cast<int>((v - origin_) / cell_), 0, dim_ - 1);
}

void TargetField::Build(const std::vector<Point>& targets, double half_extent, double cell) {
  origin_ = -half_extent;
  cell_ = cell;
  dim_ = std::max(1, static_cast<int>(std::ceil(2 * half_extent / cell)) + 1);
  positions_ = targets;
  const size_t n = targets.size();
  const size_t cells = static_cast<size_t>(dim_) * static_cast<size_t>(dim_);
  live_ = static_cast<int>(n);
  cell_begin_.assign(cells + 1, 0);
  cell_live_.assign(cells, 0);
  std::vector<int> cell_of(n);
  for (size_t i = 0; i < n; ++i) {
    cell_of[i] = CellCoord(targets[i].y) * dim_ + CellCoord(targets[i].x);
    ++cell_live_[static_cast<size_t>(cell_of[i])];
  }
  for (size_t c = 0; c < cells; ++c) cell_begin_[c + 1] = cell_begin_[c] + cell_live_[c];
  std::vector<int> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  slot_of_.assign(n, -1);
  slot_target_.assign(n, -1);
  slot_x_.assign(n, 0.0);
  slot_y_.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const int slot = fill[static_cast<size_t>(cell_of[i])]++;
    slot_of_[i] = slot;
    slot_target_[static_cast<size_t>(slot)] = static_cast<int>(i);
    slot_x_[static_cast<size_t>(slot)] = targets[i].x;
    slot_y_[static_cast<size_t>(slot)] = targets[i].y;
  }
}

template <typename Visit>
void TargetField::ForEachNear(double x, double y, double radius, Visit&& visit) const {
  const int x0 = CellCoord(x - radius), x1 = CellCoord(x + radius);
  const int y0 = CellCoord(y - radius), y1 = CellCoord(y + radius);
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const size_t c = static_cast<size_t>(cy * dim_ + cx);
      const int begin = cell_begin_[c];
      const int end = begin + cell_live_[c];
      for (int s = begin; s < end; ++s) {
        const double dx = slot_x_[static_cast<size_t>(s)] - x;
        const double dy = slot_y_[static_cast<size_t>(s)] - y;
        visit(s, dx * dx + dy * dy);
      }
    }
  }
}

int TargetField::NearestWithin(double x, double y, double radius) const {
  int best = -1;
  double best_d2 = radius * radius;
  ForEachNear(x, y, radius, [&](int slot, double d2) {
    const int target = slot_target_[static_cast<size_t>(slot)];
    if (d2 < best_d2 || (d2 == best_d2 && (best < 0 || target < best))) {
      best = target;
      best_d2 = d2;
    }
  });
  return best;
}

int TargetField::FirstWithin(double x, double y, double radius) const {
  int first = -1;
  const double r2 = radius * radius;
  ForEachNear(x, y, radius, [&](int slot, double d2) {
    const int target = slot_target_[static_cast<size_t>(slot)];
    if (d2 <= r2 && (first < 0 || target < first)) first = target;
  });
  return first;
}

int TargetField::CountWithin(double x, double y, double radius) const {
  int count = 0;
  const double r2 = radius * radius;
  ForEachNear(x, y, radius, [&](int, double d2) { count += d2 <= r2 ? 1 : 0; });
  return count;
}

void TargetField::Remove(int target) {
  const Point p = positions_[static_cast<size_t>(target)];
  const size_t c = static_cast<size_t>(CellCoord(p.y) * dim_ + CellCoord(p.x));
  const int slot = slot_of_[static_cast<size_t>(target)];
  const int last = cell_begin_[c] + cell_live_[c] - 1;
  // Move the cell's last live slot into the hole.
  const int moved = slot_target_[static_cast<size_t>(last)];
  slot_target_[static_cast<size_t>(slot)] = moved;
  slot_x_[static_cast<size_t>(slot)] = slot_x_[static_cast<size_t>(last)];
  slot_y_[static_cast<size_t>(slot)] = slot_y_[static_cast<size_t>(last)];
  slot_of_[static_cast<size_t>(moved)] = slot;
  slot_of_[static_cast<size_t>(target)] = -1;
  --cell_live_[c];
  --live_;
}

}  // namespace forage::sim
