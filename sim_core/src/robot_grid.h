// Robots hashed on a uniform grid: one intrusive doubly linked list per cell,
// updated in O(1) whenever a robot crosses a cell border. The cell side is at
// least the largest robot–robot query radius, so a query visits 3 x 3 cells.
// One occupancy bit per cell (rows of 64-bit words) lets the fast stepper
// prove large boxes empty with a few word tests.
#ifndef FORAGE_SIM_CORE_ROBOT_GRID_H_
#define FORAGE_SIM_CORE_ROBOT_GRID_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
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
    words_ = (dim_ + 63) / 64;
    occupied_.assign(static_cast<size_t>(dim_) * static_cast<size_t>(words_), 0);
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
    SetOccupied(cell, true);
  }

  // The radius around (x, y) inside which every robot lies in the box of
  // (2k+1) x (2k+1) cells centred on (x, y)'s cell, m: the distance to the
  // box's nearest side that has cells beyond it (infinite when none has).
  // Exact up to the rounding of cell borders, which callers' margins absorb.
  // k = 1 is the block that ForEachNear(x, y) visits.
  double BoxCoverage(double x, double y, int k) const {
    const int cx = CellCoord(x), cy = CellCoord(y);
    double r = INFINITY;
    auto at_most = [&r](double v) { r = v < r ? v : r; };
    if (cx - k > 0) at_most(x - (origin_ + (cx - k) * cell_));
    if (cx + k < dim_ - 1) at_most(origin_ + (cx + k + 1) * cell_ - x);
    if (cy - k > 0) at_most(y - (origin_ + (cy - k) * cell_));
    if (cy + k < dim_ - 1) at_most(origin_ + (cy + k + 1) * cell_ - y);
    return r;
  }

  // The radius of the largest box around (x, y), of half-width at most max_k
  // cells, that holds no robot outside the box of half-width `inner`, m; the
  // search stops early once the radius reaches `enough`. Found by doubling
  // the box and then halving the gap, a few occupancy-word tests per row.
  double RingCoverage(double x, double y, int inner, int max_k, double enough) const {
    const int cx = CellCoord(x), cy = CellCoord(y);
    int empty = inner, occupied = max_k + 1;  // box `empty` is known to be empty
    double coverage = BoxCoverage(x, y, inner);
    while (coverage < enough && empty < max_k) {
      const int k = std::min(2 * empty, max_k);
      if (BoxOccupied(cx, cy, inner, k)) {
        occupied = k;
        break;
      }
      empty = k;
      coverage = BoxCoverage(x, y, k);
    }
    while (coverage < enough && occupied - empty > 1) {
      const int mid = (empty + occupied) / 2;
      if (BoxOccupied(cx, cy, inner, mid)) {
        occupied = mid;
      } else {
        empty = mid;
        coverage = BoxCoverage(x, y, mid);
      }
    }
    return coverage;
  }

  // Calls visit(j) for every robot in the 3 x 3 cells around (x, y), in the
  // grid's order (rows, then columns, then each cell's list).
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

  // The same for the box of (2k+1) x (2k+1) cells around (x, y), skipping
  // empty cells through the occupancy bits (the fast stepper's list builds;
  // ForEachNear stays the plain loop that the reference stepper relies on).
  template <typename Visit>
  void ForEachInBox(double x, double y, int k, Visit&& visit) const {
    const int cx = CellCoord(x), cy = CellCoord(y);
    const int x0 = std::max(0, cx - k), x1 = std::min(dim_ - 1, cx + k);
    const int y0 = std::max(0, cy - k), y1 = std::min(dim_ - 1, cy + k);
    for (int gy = y0; gy <= y1; ++gy) {
      const uint64_t* words = &occupied_[static_cast<size_t>(gy * words_)];
      for (int w = x0 >> 6; w <= x1 >> 6; ++w) {
        uint64_t bits = words[w];
        if (w == x0 >> 6) bits &= ~uint64_t{0} << (x0 & 63);
        if (w == x1 >> 6) bits &= ~uint64_t{0} >> (63 - (x1 & 63));
        while (bits != 0) {
          const int gx = w * 64 + __builtin_ctzll(bits);
          bits &= bits - 1;
          for (int j = head_[static_cast<size_t>(gy * dim_ + gx)]; j >= 0;
               j = next_[static_cast<size_t>(j)]) {
            visit(j);
          }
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
    if (head_[static_cast<size_t>(cell_of_[ii])] < 0) SetOccupied(cell_of_[ii], false);
  }

  void SetOccupied(int cell, bool on) {
    const int row = cell / dim_, col = cell % dim_;
    uint64_t& word = occupied_[static_cast<size_t>(row * words_ + col / 64)];
    const uint64_t bit = uint64_t{1} << (col % 64);
    word = on ? (word | bit) : (word & ~bit);
  }

  // Whether any cell of row `row`, columns [c0, c1], is occupied.
  bool RowOccupied(int row, int c0, int c1) const {
    if (c0 > c1) return false;
    const uint64_t* words = &occupied_[static_cast<size_t>(row * words_)];
    const int w0 = c0 >> 6, w1 = c1 >> 6;
    const uint64_t first = ~uint64_t{0} << (c0 & 63);        // columns >= c0 of word w0
    const uint64_t last = ~uint64_t{0} >> (63 - (c1 & 63));  // columns <= c1 of word w1
    if (w0 == w1) return (words[w0] & first & last) != 0;
    if (words[w0] & first) return true;
    for (int w = w0 + 1; w < w1; ++w) {
      if (words[w] != 0) return true;
    }
    return (words[w1] & last) != 0;
  }

  // Whether any cell in the box of half-width k around (cx, cy), outside its
  // box of half-width `inner`, is occupied.
  bool BoxOccupied(int cx, int cy, int inner, int k) const {
    const int x0 = std::max(0, cx - k), x1 = std::min(dim_ - 1, cx + k);
    const int y0 = std::max(0, cy - k), y1 = std::min(dim_ - 1, cy + k);
    for (int row = y0; row <= y1; ++row) {
      const bool in_inner_rows = row >= cy - inner && row <= cy + inner;
      if (in_inner_rows
              ? RowOccupied(row, x0, cx - inner - 1) || RowOccupied(row, cx + inner + 1, x1)
              : RowOccupied(row, x0, x1)) {
        return true;
      }
    }
    return false;
  }

  double origin_ = 0.0, cell_ = 1.0, inv_cell_ = 1.0;
  int dim_ = 1, words_ = 1;
  std::vector<int> head_, next_, prev_, cell_of_;
  std::vector<uint64_t> occupied_;  // bit (row, col) = the cell holds a robot
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ROBOT_GRID_H_
