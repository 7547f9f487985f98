#include "forage/sim_core/target_layout.h"

#include <algorithm>
#include <cmath>

#include "cluster_specs.h"

namespace forage::sim {

namespace {

// Placed targets, hashed on a grid of cell size 2r so that the spacing test
// looks at 3 x 3 cells only.
class PlacedIndex {
 public:
  PlacedIndex(double range, double min_distance, int capacity)
      : origin_(-range), cell_(min_distance), min_d2_(min_distance * min_distance) {
    dim_ = std::max(1, static_cast<int>(std::ceil(2 * range / cell_)) + 1);
    head_.assign(static_cast<size_t>(dim_) * dim_, -1);
    next_.reserve(static_cast<size_t>(capacity));
    points_.reserve(static_cast<size_t>(capacity));
  }
  void Clear() {
    std::fill(head_.begin(), head_.end(), -1);
    next_.clear();
    points_.clear();
  }
  bool Free(Point p) const {
    const int cx = Cell(p.x), cy = Cell(p.y);
    for (int y = std::max(0, cy - 1); y <= std::min(dim_ - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(dim_ - 1, cx + 1); ++x) {
        for (int i = head_[static_cast<size_t>(y * dim_ + x)]; i >= 0;
             i = next_[static_cast<size_t>(i)]) {
          const double dx = points_[static_cast<size_t>(i)].x - p.x;
          const double dy = points_[static_cast<size_t>(i)].y - p.y;
          if (dx * dx + dy * dy < min_d2_) return false;
        }
      }
    }
    return true;
  }
  void Add(Point p) {
    const size_t cell = static_cast<size_t>(Cell(p.y) * dim_ + Cell(p.x));
    next_.push_back(head_[cell]);
    head_[cell] = static_cast<int>(points_.size());
    points_.push_back(p);
  }
  const std::vector<Point>& points() const { return points_; }

 private:
  int Cell(double v) const {
    return std::clamp(static_cast<int>((v - origin_) / cell_), 0, dim_ - 1);
  }
  double origin_, cell_, min_d2_;
  int dim_ = 1;
  std::vector<int> head_, next_;
  std::vector<Point> points_;
};

}  // namespace

bool MakeTargetLayout(const TrialConfig& config, Rng& rng, TargetLayout* out, std::string* error) {
  const ModelConstants& m = config.model;
  const double r = m.target_radius;
  const double spacing = m.cluster_spacing_factor * r;
  const double range = m.arena_size / 2 - m.forage_margin;
  const double lo = -range + r, hi = range - r;  // allowed target centres
  const std::vector<Point> nests = NestCentres(config);
  const double nest_clear = NestRadius(config) + r;
  const std::vector<ClusterSpec> specs = ClusterSpecs(config);

  PlacedIndex placed(range, PlacementCell(config.model), config.targets);
  std::vector<Point> cells;
  for (int attempt = 0; attempt < m.layout_attempts; ++attempt) {
    placed.Clear();
    out->clusters.clear();
    bool complete = true;
    for (const ClusterSpec& spec : specs) {
      const int rows = (spec.count + spec.side - 1) / spec.side;
      const int cols = std::min(spec.side, spec.count);
      const double max_x = hi - (cols - 1) * spacing, max_y = hi - (rows - 1) * spacing;
      if (max_x < lo || max_y < lo) {
        *error = "a cluster of side " + std::to_string(spec.side) +
                 " does not fit inside the forage range";
        return false;
      }
      bool ok = false;
      Point corner;
      for (int t = 0; t < m.placement_tries && !ok; ++t) {
        corner = {rng.Uniform(lo, max_x), rng.Uniform(lo, max_y)};
        cells.clear();
        ok = true;
        for (int k = 0; k < spec.count && ok; ++k) {
          const Point p{corner.x + (k % spec.side) * spacing, corner.y + (k / spec.side) * spacing};
          for (const Point& nest : nests) {
            const double dx = p.x - nest.x, dy = p.y - nest.y;
            if (dx * dx + dy * dy < nest_clear * nest_clear) ok = false;
          }
          ok = ok && placed.Free(p);
          cells.push_back(p);
        }
      }
      if (!ok) {
        complete = false;
        break;
      }
      for (const Point& p : cells) placed.Add(p);
      out->clusters.push_back({spec.level, spec.side, spec.count, corner});
    }
    if (complete) {
      out->targets = placed.points();
      return true;
    }
  }
  *error = "could not place " + std::to_string(config.targets) + " targets after " +
           std::to_string(m.layout_attempts) + " layout attempts of " +
           std::to_string(m.placement_tries) + " tries per cluster";
  return false;
}

}  // namespace forage::sim
