// Robots hashed on a uniform grid: one intrusive doubly linked list per cell,
// updated in O(1) whenever a robot crosses a cell border. The cell side is at
// least the largest robot–robot query radius, so a query visits 3 x 3 cells.
#ifndef FORAGE_SIM_CORE_ROBOT_GRID_H_
#define FORAGE_SIM_CORE_ROBOT_GRID_H_

#include <algorithm>
#include <cmath>
#include <vector>

namespace forage::sim {

class RobotGrid {
 public:
  // Allocates for `robots` robots in [-half_extent, half_extent]^2.
  void Init(int robots, double half_extent, double cell) {
    origin_ = -half_extent;
    cell_ = cell;
    inv_cell_ = 1.0 / cell;
    dim_ = std::max(1, static_cast<int>(std::ceil(2 * half_extent / cell)) + 1);
    head_.assign(static_cast<size_t>(dim_) * static_cast<size_t>(dim_), -1);
    next_.assign(static_cast<size_t>(robots), -1);
    prev_.assign(static_cast<size_t>(robots), -1);
    cell_of_.assign(static_cast<size_t>(robots), -1);
  }

  int CellCoord(double v) const {
    return std::clamp(static_cast<int>((v - origin_) * inv_cell_), 0, dim_ - 1);
  }
  int CellOf(double x, double y) const { return CellCoord(y) * dim_ + CellCoord(x); }

  // Puts robot `i` in the cell of (x, y), first removing it from its old one.
  void Update(int i, double x, double y) {
    const int cell = CellOf(x, y);
    const size_t ii = static_cast<size_t>(i);
    if (cell == cell_of_[ii]) return;
    if (cell_of_[ii] >= 0) Unlink(i);
    cell_of_[ii] = cell;
    prev_[ii] = -1;
    next_[ii] = head_[static_cast<size_t>(cell)];
    if (next_[ii] >= 0) prev_[static_cast<size_t>(next_[ii])] = i;
    head_[static_cast<size_t>(cell)] = i;
  }

  // The radius around (x, y) inside which every robot lies in the 3 x 3 cells
  // that ForEachNear(x, y) visits, m (infinite where the block reaches the
  // grid's edge on every side). Exact up to rounding of the cell borders.
  double CoverageRadius(double x, double y) const {
    const int cx = CellCoord(x), cy = CellCoord(y);
    double r = INFINITY;
    auto at_most = [&r](double v) { r = v < r ? v : r; };
    if (cx > 0) at_most(x - (origin_ + (cx - 1) * cell_));
    if (cx < dim_ - 2) at_most(origin_ + (cx + 2) * cell_ - x);
    if (cy > 0) at_most(y - (origin_ + (cy - 1) * cell_));
    if (cy < dim_ - 2) at_most(origin_ + (cy + 2) * cell_ - y);
    return r;
  }

  // Calls visit(j) for every robot in the 3 x 3 cells around (x, y).
  template <typename Visit>
  void ForEachNear(double x, double y, Visit&& visit) const {
    const int cx = CellCoord(x), cy = CellCoord(y);
    const int x0 = std::max(0, cx - 1), x1 = std::min(dim_ - 1, cx + 1);
    const int y0 = std::max(0, cy - 1), y1 = std::min(dim_ - 1, cy + 1);
    for (int gy = y0; gy <= y1; ++gy) {
      for (int gx = x0; gx <= x1; ++gx) {
        for (int j = head_[static_cast<size_t>(gy * dim_ + gx)]; j >= 0;
             j = next_[static_cast<size_t>(j)]) {
          visit(j);
        }
      }
    }
  }

 private:
  void Unlink(int i) {
    const size_t ii = static_cast<size_t>(i);
    if (prev_[ii] >= 0) {
      next_[static_cast<size_t>(prev_[ii])] = next_[ii];
    } else {
      head_[static_cast<size_t>(cell_of_[ii])] = next_[ii];
    }
    if (next_[ii] >= 0) prev_[static_cast<size_t>(next_[ii])] = prev_[ii];
  }

  double origin_ = 0.0, cell_ = 1.0, inv_cell_ = 1.0;
  int dim_ = 1;
  std::vector<int> head_, next_, prev_, cell_of_;
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ROBOT_GRID_H_
