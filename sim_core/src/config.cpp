// Validation and derived values of the plain config structs.
#include "forage/sim_core/config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cluster_specs.h"

namespace forage::sim {

const char* const kGeneNames[kGenomeSize] = {kGenes[0].name, kGenes[1].name, kGenes[2].name,
                                             kGenes[3].name, kGenes[4].name, kGenes[5].name,
                                             kGenes[6].name};

void GenomeToArray(const Genome& g, double out[kGenomeSize]) {
  out[0] = g.pss;
  out[1] = g.prn;
  out[2] = g.usv;
  out[3] = g.risd;
  out[4] = g.rsf;
  out[5] = g.rlp;
  out[6] = g.rpd;
}

Genome GenomeFromArray(const double genes[kGenomeSize]) {
  Genome g;
  g.pss = genes[0];
  g.prn = genes[1];
  g.usv = genes[2];
  g.risd = genes[3];
  g.rsf = genes[4];
  g.rlp = genes[5];
  g.rpd = genes[6];
  return g;
}

namespace {

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Collects problems with a field-path prefix.
class Checker {
 public:
  explicit Checker(std::vector<ConfigProblem>* out) : out_(out) {}

  void Fail(const std::string& field, const std::string& message) {
    out_->push_back({field, message});
  }
  // Finite and > 0.
  void Positive(const std::string& field, double v) {
    if (!std::isfinite(v) || v <= 0.0) Fail(field, "must be > 0 (got " + Num(v) + ")");
  }
  // Finite and >= 0.
  void NonNegative(const std::string& field, double v) {
    if (!std::isfinite(v) || v < 0.0) Fail(field, "must be >= 0 (got " + Num(v) + ")");
  }
  void InRange(const std::string& field, double v, double lo, double hi) {
    if (!std::isfinite(v) || v < lo || v > hi) {
      Fail(field, "must be within [" + Num(lo) + ", " + Num(hi) + "] (got " + Num(v) + ")");
    }
  }

 private:
  std::vector<ConfigProblem>* out_;
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kLongest = 1e7;  // s, the longest trial

// Ticks per second for bounds that divide by it; an invalid rate (reported on
// its own) counts as 1 so that the other checks still run.
double CheckedTicksPerSecond(const ModelConstants& m) {
  return m.ticks_per_second >= 1 ? m.ticks_per_second : 1;
}

// The constants the ARGoS-derived profiles (every profile but SPEC) read.
void ValidateArgosMotion(const ModelConstants& m, Checker& c) {
  c.NonNegative("model.wall_inset", m.wall_inset);
  if (m.walls && std::isfinite(m.arena_size) &&
      !(m.wall_inset + m.robot_radius < m.arena_size / 2)) {
    c.Fail("model.wall_inset", "leaves no room inside the walls");
  }
  if (m.start_layout == StartLayout::kUniformBox) {
    c.InRange("model.start_box_width", m.start_box_width, 1e-6, m.arena_size);
    c.InRange("model.start_box_height", m.start_box_height, 1e-6, m.arena_size);
  }
  c.Positive("model.proximity_range", m.proximity_range);
  if (m.proximity_rays < 1 || m.proximity_rays > kMaxProximityRays) {
    c.Fail("model.proximity_rays", "must be within [1, " + std::to_string(kMaxProximityRays) +
                                       "] (got " + std::to_string(m.proximity_rays) + ")");
  }
  c.Positive("model.wheel_track", m.wheel_track);
  c.Positive("model.turn_wheel_speed", m.turn_wheel_speed);
  if (m.ticks_per_second >= 1 &&
      2 * m.turn_wheel_speed / m.wheel_track / m.ticks_per_second >= kPi / 2) {
    c.Fail("model.turn_wheel_speed", "turns a robot a quarter turn or more in one tick");
  }
  c.Positive("model.turn_arc_per_degree", m.turn_arc_per_degree);
  c.InRange("model.turn_efficiency", m.turn_efficiency, 0.01, 1.0);
  c.InRange("model.contact_slide", m.contact_slide, 0.0, 1.0);
  c.InRange("model.contact_push", m.contact_push, 0.0, 1.0);
  if (m.contact_depth < 1 || m.contact_depth > kMaxContactDepth) {
    c.Fail("model.contact_depth", "must be within [1, " + std::to_string(kMaxContactDepth) + "]");
  }
}

// The pheromone bookkeeping only the CPFA_ARGOS profile reads (0 = off).
void ValidateCpfaArgosPheromones(const ModelConstants& m, Checker& c) {
  const double tps = CheckedTicksPerSecond(m);
  c.InRange("model.pheromone_stamp", m.pheromone_stamp, 0.0, kLongest);
  // Weights are refreshed on ticks, so a period under one tick cannot be kept.
  if (m.pheromone_refresh != 0.0) {
    c.InRange("model.pheromone_refresh", m.pheromone_refresh, 1.0 / tps, kLongest);
  }
}

// The constants only the IANT_ARGOS_* profiles read.
void ValidateIantMotion(const ModelConstants& m, Checker& c) {
  c.Positive("model.proximity_clear_length", m.proximity_clear_length);
  const double tps = CheckedTicksPerSecond(m);
  // A tick's move must stay below a body radius (bodies are tested at the end
  // of a move) and a tick's turn below a quarter turn.
  const double fastest_wheel = m.robot_radius * tps;
  c.InRange("model.avoid_outer_wheel", m.avoid_outer_wheel, 0.0, fastest_wheel);
  c.InRange("model.avoid_inner_wheel", m.avoid_inner_wheel, 0.0, fastest_wheel);
  if (m.wheel_track > 0 &&
      std::fabs(m.avoid_outer_wheel - m.avoid_inner_wheel) / m.wheel_track / tps >= kPi / 2) {
    c.Fail("model.avoid_outer_wheel", "turns a robot a quarter turn or more in one tick");
  }
  if (!(m.avoid_outer_wheel > 0 || m.avoid_inner_wheel > 0)) {
    c.Fail("model.avoid_outer_wheel", "an avoidance with both wheels still never ends");
  }
  // A heading tolerance under half a turn tick makes every turn overshoot it.
  if (m.wheel_track > 0 && m.heading_tolerance < m.turn_wheel_speed / m.wheel_track / tps) {
    c.Fail("model.heading_tolerance", "must be at least half of one tick's turn (" +
                                          Num(m.turn_wheel_speed / m.wheel_track / tps) +
                                          " rad), or turns never end");
  }
  c.InRange("model.straight_run_min", m.straight_run_min, 0.0, kLongest);
  c.InRange("model.straight_run_max", m.straight_run_max, 0.0, kLongest);
  if (m.straight_run_max < m.straight_run_min) {
    c.Fail("model.straight_run_max",
           "must be at least model.straight_run_min (got " + Num(m.straight_run_max) + ")");
  }
  c.InRange("model.pickup_pause", m.pickup_pause, 0.0, kLongest);
  c.InRange("model.pheromone_clock", m.pheromone_clock, 1.0 / tps, kLongest);
  // Search steps and edge destinations are pulled 0.2 m inside the forage range.
  if (std::isfinite(m.arena_size) && m.arena_size / 2 - m.forage_margin <= 0.2) {
    c.Fail("model.arena_size", "leaves no forage range 0.2 m inside its border");
  }
}

void ValidateModel(const ModelConstants& m, Checker& c) {
  c.Positive("model.arena_size", m.arena_size);
  c.NonNegative("model.forage_margin", m.forage_margin);
  if (std::isfinite(m.arena_size) && m.forage_margin >= m.arena_size / 2) {
    c.Fail("model.forage_margin", "must be smaller than half the arena size (model.arena_size " +
                                      Num(m.arena_size) + " m)");
  }
  if (m.ticks_per_second < 1 || m.ticks_per_second > 1000) {
    c.Fail("model.ticks_per_second",
           "must be within [1, 1000] (got " + std::to_string(m.ticks_per_second) + ")");
  }
  c.Positive("model.robot_radius", m.robot_radius);
  c.Positive("model.forward_speed", m.forward_speed);
  // (With a radius that is no size at all, that is the problem to report.)
  if (m.ticks_per_second >= 1 && m.robot_radius > 0 &&
      m.forward_speed / m.ticks_per_second >= m.robot_radius) {
    c.Fail("model.forward_speed",
           "moves a robot its own radius or more in one tick; raise ticks_per_second");
  }
  c.Positive("model.turn_rate", m.turn_rate);
  c.InRange("model.heading_tolerance", m.heading_tolerance, 1e-6, kPi);
  c.Positive("model.arrival_tolerance", m.arrival_tolerance);
  c.Positive("model.collision_distance", m.collision_distance);
  c.InRange("model.collision_half_angle", m.collision_half_angle, 0.0, kPi);
  c.InRange("model.avoidance_turn_extra", m.avoidance_turn_extra, 0.0, kPi);
  c.NonNegative("model.avoidance_forward", m.avoidance_forward);
  c.Positive("model.decision_interval", m.decision_interval);
  c.Positive("model.scan_interval", m.scan_interval);
  c.Positive("model.start_spacing", m.start_spacing);
  if (m.start_spacing < 2 * m.robot_radius) {
    c.Fail("model.start_spacing",
           "must be at least twice model.robot_radius (robots would overlap)");
  }
  c.Positive("model.search_step", m.search_step);
  c.Positive("model.detection_radius", m.detection_radius);
  c.NonNegative("model.density_radius", m.density_radius);
  if (!(m.pheromone_threshold > 0.0 && m.pheromone_threshold < 1.0)) {
    c.Fail("model.pheromone_threshold",
           "must be within (0, 1) (got " + Num(m.pheromone_threshold) + ")");
  }
  c.Positive("model.cpfa_nest_radius", m.cpfa_nest_radius);
  c.Positive("model.mpfa_nest_radius", m.mpfa_nest_radius);
  c.Positive("model.target_radius", m.target_radius);
  if (m.placement_tries < 1) c.Fail("model.placement_tries", "must be at least 1");
  // Closer than 2 radii, neighbours in a cluster would break the spacing rule.
  if (!(m.cluster_spacing_factor >= 2.0) || !std::isfinite(m.cluster_spacing_factor)) {
    c.Fail("model.cluster_spacing_factor",
           "must be a finite number of at least 2 (targets keep 2 radii apart), got " +
               Num(m.cluster_spacing_factor));
  }
  if (m.cluster_side < 1 || m.cluster_side > 64) {
    c.Fail("model.cluster_side", "must be within [1, 64], got " + std::to_string(m.cluster_side));
  }
  if (m.layout_attempts < 1) c.Fail("model.layout_attempts", "must be at least 1");
  if (m.profile != ModelProfile::kSpec) ValidateArgosMotion(m, c);
  if (m.profile == ModelProfile::kCpfaArgos) ValidateCpfaArgosPheromones(m, c);
  // Only the IANT_ARGOS controllers implement it.
  if (m.informed_search_rule == InformedSearchRule::kDeterministicDecay &&
      !IsIantProfile(m.profile)) {
    c.Fail("model.informed_search_rule", "DETERMINISTIC_DECAY is the IANT_ARGOS profiles' rule");
  }
  if (IsIantProfile(m.profile)) ValidateIantMotion(m, c);
}

bool ModelUsable(const std::vector<ConfigProblem>& problems) {
  for (const ConfigProblem& p : problems) {
    if (p.field.rfind("model.", 0) == 0) return false;
  }
  return true;
}

}  // namespace

double TargetFieldCell(const ModelConstants& m) {
  return std::max({m.detection_radius, m.density_radius, 3 * m.target_radius});
}

double RobotGridCell(const ModelConstants& m) {
  const double step_length = m.forward_speed * (1.0 / m.ticks_per_second);
  const double reach = std::max(m.collision_distance, 2 * m.robot_radius + step_length);
  if (m.profile == ModelProfile::kSpec) return reach + 1e-9;
  // A proximity ray sees another body out to this centre distance.
  return std::max(reach, 2 * m.robot_radius + m.proximity_range) + 1e-9;
}

double PlacementCell(const ModelConstants& m) { return 2 * m.target_radius; }

double NestRadius(const TrialConfig& config) {
  return config.algorithm == Algorithm::kCpfa ? config.model.cpfa_nest_radius
                                              : config.model.mpfa_nest_radius;
}

std::vector<Point> NestCentres(const TrialConfig& config) {
  if (config.algorithm == Algorithm::kCpfa) return {Point{0.0, 0.0}};
  if (!config.nest_positions.empty()) return config.nest_positions;
  const int n = config.nests;
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9));
  const int rows = (n + cols - 1) / cols;
  const double w = config.model.arena_size;
  std::vector<Point> centres;
  centres.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int col = i % cols;
    const int row = i / cols;
    centres.push_back({(col + 0.5) * w / cols - w / 2, (row + 0.5) * w / rows - w / 2});
  }
  return centres;
}

namespace {

// Robots of two nests whose start grids (with `side` points a side, the
// fullest nest's, `per_nest` points) would put two bodies closer than a body's
// diameter start overlapping, locked in contact: nests at one place, or too
// close for their grids. Every such pair of nests is reported.
void CheckStartGridsApart(const TrialConfig& config, const std::vector<Point>& nests, int per_nest,
                          int side, Checker* c) {
  const ModelConstants& m = config.model;
  const double offset = (side - 1) * m.start_spacing / 2;
  const double contact = 2 * m.robot_radius;
  const double extent = 2 * offset + contact;  // the most two grid points of two nests can differ
  for (size_t a = 0; a < nests.size(); ++a) {
    for (size_t b = a + 1; b < nests.size(); ++b) {
      const double dx = nests[b].x - nests[a].x, dy = nests[b].y - nests[a].y;
      if (std::fabs(dx) >= extent || std::fabs(dy) >= extent) continue;
      bool overlap = false;
      for (int i = 0; i < per_nest && !overlap; ++i) {
        for (int j = 0; j < per_nest && !overlap; ++j) {
          const double px = dx + ((j % side) - (i % side)) * m.start_spacing;
          const double py = dy + ((j / side) - (i / side)) * m.start_spacing;
          overlap = px * px + py * py < contact * contact;
        }
      }
      if (!overlap) continue;
      const std::string field = config.nest_positions.empty() ? "nests" : "nest_positions";
      c->Fail(field, "nests " + std::to_string(a) + " at (" + Num(nests[a].x) + ", " +
                         Num(nests[a].y) + ") and " + std::to_string(b) + " at (" +
                         Num(nests[b].x) + ", " + Num(nests[b].y) +
                         ") are so close that robots on their start grids would overlap; move "
                         "them apart (or lower robots or model.start_spacing)");
    }
  }
}

}  // namespace

// Every cluster of the distribution must fit inside the forage range: the
// layout cannot place one that does not, whatever the seed, so every trial
// of such a config would fail.
void CheckClustersFit(const TrialConfig& config, double range, Checker* c) {
  const ModelConstants& m = config.model;
  const double spacing = m.cluster_spacing_factor * m.target_radius;
  const double room = 2 * (range - m.target_radius);  // across the allowed target centres
  int widest = 1;
  for (const ClusterSpec& spec : ClusterSpecs(config)) {
    const int rows = (spec.count + spec.side - 1) / spec.side;
    widest = std::max({widest, rows, std::min(spec.side, spec.count)});
  }
  if ((widest - 1) * spacing > room) {
    const bool clustered = config.distribution == TargetDistribution::kClustered;
    c->Fail(clustered ? "model.cluster_side" : "model.cluster_spacing_factor",
            "a cluster " + std::to_string(widest) + " targets across, " + Num(spacing) +
                " m apart (cluster_spacing_factor x target_radius), spans " +
                Num((widest - 1) * spacing) + " m, more than the " + Num(room) +
                " m of the forage range: no trial could place it");
  }
}

namespace {

// The counts and the length, each on its own.
void CheckCounts(const TrialConfig& config, Checker& c) {
  if (config.robots < 1) {
    c.Fail("robots", "must be at least 1 (got " + std::to_string(config.robots) + ")");
  }
  if (config.robots > 100000) c.Fail("robots", "must be at most 100000");
  if (config.distribution == TargetDistribution::kPowerLawCopies && config.targets % 256 != 0) {
    c.Fail("targets", "POWER_LAW_COPIES needs a multiple of 256 targets (got " +
                          std::to_string(config.targets) + ")");
  }
  if (config.targets < 0) {
    c.Fail("targets", "must be >= 0 (got " + std::to_string(config.targets) + ")");
  }
  c.Positive("length_seconds", config.length_seconds);
  if (std::isfinite(config.length_seconds) && config.length_seconds > 1e7) {
    c.Fail("length_seconds", "must be at most 1e7 s");
  }
  if (config.algorithm == Algorithm::kMpfa) {
    if (config.nests < 1 || config.nests > 1024) {
      c.Fail("nests", "must be within [1, 1024] (got " + std::to_string(config.nests) + ")");
    }
    if (!config.nest_positions.empty() &&
        static_cast<int>(config.nest_positions.size()) != config.nests) {
      c.Fail("nest_positions", "has " + std::to_string(config.nest_positions.size()) +
                                   " entries but nests is " + std::to_string(config.nests));
    }
  }
}

// Memory and time, checked before anything is sized by them: false when a
// grid, the tick count or the robot-ticks are beyond their bounds.
bool CheckSizes(const TrialConfig& config, Checker& c) {
  const ModelConstants& m = config.model;
  const struct {
    const char* what;
    const char* cell_field;
    double extent, cell;
  } grids[] = {
      {"target field", "model.detection_radius", m.arena_size, TargetFieldCell(m)},
      {"robot grid", "model.collision_distance", m.arena_size, RobotGridCell(m)},
      {"target placement grid", "model.target_radius", m.arena_size - 2 * m.forage_margin,
       PlacementCell(m)},
  };
  for (const auto& g : grids) {
    const double side = std::ceil(g.extent / g.cell) + 1;
    if (side * side > static_cast<double>(kMaxGridCells)) {
      c.Fail("model.arena_size", Num(m.arena_size) + " m needs a " + Num(side) + " x " + Num(side) +
                                     " " + g.what + " of " + Num(g.cell) + " m cells; at most " +
                                     std::to_string(kMaxGridCells) +
                                     " cells: use a smaller arena or a larger " + g.cell_field);
      return false;
    }
  }
  const double ticks = std::round(config.length_seconds * m.ticks_per_second);
  if (std::isfinite(config.length_seconds) && config.length_seconds > 0 && ticks < 1) {
    // A trial of no tick has no rate to report (it came out as nan).
    c.Fail("length_seconds", Num(config.length_seconds) + " s at " +
                                 std::to_string(m.ticks_per_second) +
                                 " ticks/s is less than one tick");
    return false;
  }
  if (ticks > static_cast<double>(kMaxTicks)) {
    c.Fail("length_seconds", Num(config.length_seconds) + " s at " +
                                 std::to_string(m.ticks_per_second) + " ticks/s is " + Num(ticks) +
                                 " ticks; at most " + std::to_string(kMaxTicks));
    return false;
  }
  if (ticks * config.robots > kMaxRobotTicks) {
    c.Fail("robots", std::to_string(config.robots) + " robots for " + Num(ticks) + " ticks is " +
                         Num(ticks * config.robots) + " robot-ticks per trial; at most " +
                         Num(kMaxRobotTicks));
    return false;
  }
  return true;
}

// Geometry that needs a sane model: nests inside the forage range, starting
// grids inside the arena, and room for the targets.
void CheckGeometry(const TrialConfig& config, Checker& c) {
  const ModelConstants& m = config.model;
  const double range = m.arena_size / 2 - m.forage_margin;
  const double nest_r = NestRadius(config);
  const std::vector<Point> nests = NestCentres(config);
  bool nests_inside = true;
  for (size_t i = 0; i < config.nest_positions.size(); ++i) {
    const Point& p = config.nest_positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) + nest_r > range ||
        std::fabs(p.y) + nest_r > range) {
      c.Fail("nest_positions[" + std::to_string(i) + "]",
             "nest (" + Num(p.x) + ", " + Num(p.y) + ") with radius " + Num(nest_r) +
                 " is not inside the arena's forage range +-" + Num(range));
      nests_inside = false;
    }
  }
  const double nest_area = static_cast<double>(nests.size()) * kPi * nest_r * nest_r;
  if (nest_area >= 4 * range * range) {
    c.Fail(config.nest_positions.empty() ? "nests" : "nest_positions",
           std::to_string(nests.size()) + " nests of radius " + Num(nest_r) +
               " m cover the whole forage range (" + Num(2 * range) + " m square)");
    return;  // nothing else fits either
  }
  // A nest outside the arena is the problem; its robots' grid is not another.
  if (!nests_inside) return;
  const int per_nest =
      (config.robots + static_cast<int>(nests.size()) - 1) / static_cast<int>(nests.size());
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(per_nest)) - 1e-9));
  const double half_grid = (side - 1) * m.start_spacing / 2 + m.robot_radius;
  const bool in_boxes =
      m.profile != ModelProfile::kSpec && m.start_layout == StartLayout::kUniformBox;
  if (in_boxes) {
    // Random placement without overlap stalls well before the densest packing:
    // allow bodies to cover at most 40 % of a box.
    const double covered = per_nest * kPi * m.robot_radius * m.robot_radius;
    if (covered > 0.4 * m.start_box_width * m.start_box_height) {
      c.Fail("robots", std::to_string(per_nest) + " robots per nest do not fit in a " +
                           Num(m.start_box_width) + " x " + Num(m.start_box_height) +
                           " m start box (bodies may cover 40 % of it); enlarge "
                           "model.start_box_width / start_box_height");
    }
  }
  for (const Point& p : nests) {
    if (in_boxes) break;  // the boxes are checked above; no grid is used
    if (std::fabs(p.x) + half_grid > m.arena_size / 2 ||
        std::fabs(p.y) + half_grid > m.arena_size / 2) {
      c.Fail("robots", std::to_string(config.robots) +
                           " robots do not fit on their start grid inside the arena");
      break;
    }
  }
  if (!in_boxes) CheckStartGridsApart(config, nests, per_nest, side, &c);
  // Half the square lattice of spacing 3r over the free forage area: beyond
  // that, random placement with the 2r spacing rule stalls.
  const double spacing = 3 * m.target_radius;
  const double free_area = std::max(0.0, 4 * range * range - static_cast<double>(nests.size()) *
                                                                 kPi * (nest_r + m.target_radius) *
                                                                 (nest_r + m.target_radius));
  const double capacity = std::floor(0.5 * free_area / (spacing * spacing));
  if (config.targets > capacity) {
    const double forage_area = 4 * range * range;
    // Where the nests take most of the room, they are what to change.
    const std::string nests_note = free_area < 0.5 * forage_area
                                       ? "; the " + std::to_string(nests.size()) +
                                             " nests and the clearance around them take " +
                                             Num(std::round(forage_area - free_area)) + " of the " +
                                             Num(std::round(forage_area)) + " m^2 forage area"
                                       : "";
    c.Fail("targets", "more targets (" + std::to_string(config.targets) +
                          ") than can be placed in this arena (at most " + Num(capacity) + ")" +
                          nests_note);
    return;
  }
  CheckClustersFit(config, range, &c);
}

}  // namespace

std::vector<ConfigProblem> Validate(const TrialConfig& config) {
  std::vector<ConfigProblem> problems;
  Checker c(&problems);
  ValidateModel(config.model, c);
  CheckCounts(config, c);
  const bool nests_usable = config.algorithm == Algorithm::kCpfa || config.nests >= 1;
  if (!ModelUsable(problems) || config.robots < 1 || !nests_usable) return problems;
  if (CheckSizes(config, c)) CheckGeometry(config, c);
  return problems;
}

std::vector<ConfigProblem> Validate(const Genome& genome, const GenomeBounds& bounds) {
  std::vector<ConfigProblem> problems;
  Checker c(&problems);
  double genes[kGenomeSize];
  GenomeToArray(genome, genes);
  for (int i = 0; i < kGenomeSize; ++i) {
    c.InRange(kGeneNames[i], genes[i], bounds.lower[i], bounds.upper[i]);
  }
  return problems;
}

}  // namespace forage::sim
