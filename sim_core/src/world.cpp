// World construction, the tick loop and read-only views.
#include "forage/sim_core/world.h"

#include <algorithm>
#include <cmath>

#include "argos_controller.h"
#include "forage/sim_core/target_layout.h"
#include "iant_controller.h"
#include "motion.h"
#include "proximity_sensor.h"
#include "world_state.h"

namespace forage::sim {

namespace {

constexpr double kPi = 3.141592653589793;

// Seed domains inside one trial, so that the layout depends on the seed only
// (every genome of a generation sees the same targets and start poses).
constexpr uint64_t kLayoutStream = 1;
constexpr uint64_t kBehaviourStream = 2;
constexpr uint64_t kStartStream = 3;

int Ticks(double seconds, int tps) {
  return std::max(1, static_cast<int>(std::lround(seconds * tps)));
}

template <typename T>
void Fill(std::vector<T>& v, int n, T value) {
  v.assign(static_cast<size_t>(n), value);
}

void SizeRobotArrays(WorldState& s) {
  const int n = s.n;
  Fill(s.x, n, 0.0);
  Fill(s.y, n, 0.0);
  Fill(s.hx, n, 1.0);
  Fill(s.hy, n, 0.0);
  Fill(s.dest_x, n, 0.0);
  Fill(s.dest_y, n, 0.0);
  Fill(s.mode, n, RobotMode::kDeparting);
  Fill<uint8_t>(s.driving, n, 0);
  Fill(s.avoid, n, Avoid::kNone);
  Fill(s.avoid_turn, n, 0.0);
  Fill(s.avoid_forward, n, 0.0);
  Fill<uint8_t>(s.carrying, n, 0);
  Fill<uint8_t>(s.informed, n, 0);
  Fill<uint8_t>(s.frozen, n, 0);
  Fill(s.fid_x, n, 0.0);
  Fill(s.fid_y, n, 0.0);
  Fill<int32_t>(s.density_k, n, 1);
  Fill<int32_t>(s.search_steps, n, 0);
  Fill<int32_t>(s.home_nest, n, 0);
  Fill<int32_t>(s.return_nest, n, 0);
  Fill<int64_t>(s.collision_ticks, n, 0);
  Fill<int64_t>(s.travel_ticks, n, 0);
  Fill<int64_t>(s.search_ticks, n, 0);
  Fill<int32_t>(s.deliveries, n, 0);
  Fill<int32_t>(s.pickups, n, 0);
  s.neighbours.Init(n);
}

// The fast stepper's bounds (world_state.h). The margins dwarf every rounding
// error of the quantities they bound (positions ~10 m, computed to ~1e-15).
void SetFastPathBounds(WorldState& s) {
  const ModelConstants& m = s.m;
  constexpr double kDistanceMargin = 1e-7;  // m
  constexpr double kRelativeMargin = 1e-9;
  // A straight run lands on its destination from up to step_length + 1e-9 away.
  const double longest_move = s.step_length + 2e-9;
  s.closing_per_tick = 2 * longest_move;
  const double contact_clear = 2 * m.robot_radius + longest_move + kDistanceMargin;
  s.contact_clear_d2 = contact_clear * contact_clear;
  s.clear_distance = std::max(m.collision_distance + kDistanceMargin, contact_clear);
  const double half_pi = kPi / 2;
  const double aligned = m.heading_tolerance;
  const double full_turn = std::max(m.heading_tolerance, s.turn_step);
  s.sin2_aligned =
      aligned < half_pi ? std::sin(aligned) * std::sin(aligned) * (1 - kRelativeMargin) : -1.0;
  s.sin2_full_turn = full_turn < half_pi
                         ? std::sin(full_turn) * std::sin(full_turn) * (1 + kRelativeMargin)
                         : -1.0;
}

// Home nests balanced (counts differ by at most one) and shuffled; each nest's
// robots start on a square grid of start_spacing centred on it, facing a
// uniformly random direction; every first trip is uninformed.
void PlaceRobots(WorldState& s, Rng& start) {
  const int nests = static_cast<int>(s.nests.size());
  for (int i = 0; i < s.n; ++i) s.home_nest[static_cast<size_t>(i)] = i % nests;
  for (int i = s.n - 1; i > 0; --i) {
    const int j = static_cast<int>(start.Below(static_cast<uint32_t>(i + 1)));
    std::swap(s.home_nest[static_cast<size_t>(i)], s.home_nest[static_cast<size_t>(j)]);
  }
  std::vector<int> members;
  for (int nest = 0; nest < nests; ++nest) {
    members.clear();
    for (int i = 0; i < s.n; ++i) {
      if (s.home_nest[static_cast<size_t>(i)] == nest) members.push_back(i);
    }
    if (s.m.profile != ModelProfile::kSpec && s.m.start_layout == StartLayout::kUniformBox) {
      continue;  // PlaceInBoxes below
    }
    const int count = static_cast<int>(members.size());
    const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)) - 1e-9));
    const double offset = (side - 1) * s.m.start_spacing / 2;
    for (int k = 0; k < count; ++k) {
      const size_t i = static_cast<size_t>(members[static_cast<size_t>(k)]);
      s.x[i] = s.nests[static_cast<size_t>(nest)].x + (k % side) * s.m.start_spacing - offset;
      s.y[i] = s.nests[static_cast<size_t>(nest)].y + (k / side) * s.m.start_spacing - offset;
      s.return_nest[i] = nest;
      if (s.m.profile == ModelProfile::kCpfaArgos) {
        // CPFA-ARGoS: every robot faces +x and first heads for its nest's centre.
        SetDestination(s, static_cast<int>(i), s.nests[static_cast<size_t>(nest)].x,
                       s.nests[static_cast<size_t>(nest)].y);
        continue;
      }
      const double heading = start.Uniform(-kPi, kPi);
      s.hx[i] = std::cos(heading);
      s.hy[i] = std::sin(heading);
    }
  }
  for (int i = 0; i < s.n; ++i) {
    s.grid.Update(i, s.x[static_cast<size_t>(i)], s.y[static_cast<size_t>(i)]);
    if (s.m.profile == ModelProfile::kSpec) SetBorderDestination(s, i);
  }
}

// START_LAYOUT UNIFORM_BOX: each robot uniform in its home nest's start box,
// redrawn while it would overlap a robot placed before it or leave the body
// limit; facing a uniformly random direction, destination where it stands.
bool PlaceInBoxes(WorldState& s, Rng& start, std::string* error) {
  constexpr int kTries = 10000;
  const double w = s.m.start_box_width / 2, h = s.m.start_box_height / 2;
  for (int i = 0; i < s.n; ++i) {
    const size_t ii = static_cast<size_t>(i);
    const Point c = s.nests[static_cast<size_t>(s.home_nest[ii])];
    bool placed = false;
    for (int t = 0; t < kTries && !placed; ++t) {
      const double x = c.x + start.Uniform(-w, w), y = c.y + start.Uniform(-h, h);
      if (std::fabs(x) > s.body_limit || std::fabs(y) > s.body_limit) continue;
      placed = true;
      for (int j = 0; j < i && placed; ++j) {
        const double dx = s.x[static_cast<size_t>(j)] - x, dy = s.y[static_cast<size_t>(j)] - y;
        placed = dx * dx + dy * dy >= s.contact_d2;
      }
      if (placed) {
        s.x[ii] = x;
        s.y[ii] = y;
      }
    }
    if (!placed) {
      *error = "cannot place robot " + std::to_string(i) + " in its start box of " +
               std::to_string(s.m.start_box_width) + " x " + std::to_string(s.m.start_box_height) +
               " m without overlap; enlarge model.start_box_width / start_box_height";
      return false;
    }
    const double heading = start.Uniform(-kPi, kPi);
    s.hx[ii] = std::cos(heading);
    s.hy[ii] = std::sin(heading);
    s.grid.Update(i, s.x[ii], s.y[ii]);
    SetDestination(s, i, s.x[ii], s.y[ii]);
  }
  return true;
}

}  // namespace

std::unique_ptr<World> World::Create(const TrialConfig& config, const Genome& genome, uint64_t seed,
                                     std::string* error, Stepper stepper) {
  auto state = std::make_unique<WorldState>(MixSeed(seed, kBehaviourStream));
  WorldState& s = *state;
  s.config = config;
  s.m = config.model;
  s.genome = genome;
  s.stepper = stepper;
  const ModelConstants& m = s.m;
  const int tps = m.ticks_per_second;
  s.dt = 1.0 / tps;
  s.step_length = m.forward_speed * s.dt;
  s.turn_step = m.turn_rate * s.dt;
  s.cos_turn = std::cos(s.turn_step);
  s.sin_turn = std::sin(s.turn_step);
  s.forage_range = m.arena_size / 2 - m.forage_margin;
  s.body_limit = m.arena_size / 2 - m.robot_radius;
  s.wall_face = m.arena_size / 2 - m.wall_inset;
  if (m.profile != ModelProfile::kSpec && m.walls) s.body_limit = s.wall_face - m.robot_radius;
  s.cos_sector = std::cos(m.collision_half_angle);
  s.collision_d2 = m.collision_distance * m.collision_distance;
  s.contact_d2 = 4 * m.robot_radius * m.robot_radius;
  s.arrival_d2 = m.arrival_tolerance * m.arrival_tolerance;
  s.decision_ticks = Ticks(m.decision_interval, tps);
  s.scan_ticks = Ticks(m.scan_interval, tps);
  s.total_ticks = std::llround(config.length_seconds * tps);
  s.ticks_per_minute = 60LL * tps;
  s.nests = NestCentres(config);
  const double nest_r = NestRadius(config);
  s.nest_radius2 = nest_r * nest_r;
  s.n = config.robots;

  Rng layout_rng(MixSeed(seed, kLayoutStream));
  TargetLayout layout;
  if (!MakeTargetLayout(config, layout_rng, &layout, error)) return nullptr;
  const double half = m.arena_size / 2;
  s.targets.Build(layout.targets, half, TargetFieldCell(m));
  s.grid.Init(s.n, half, RobotGridCell(m));
  SizeRobotArrays(s);
  if (m.profile != ModelProfile::kSpec) InitProximityRays(s);
  if (m.profile == ModelProfile::kCpfaArgos) s.argos.Init(s.n, m, s.dt);
  // CPFA-ARGoS keeps decayed weights that change only when it refreshes them
  // (s.argos is empty, so its period 0, under every other profile).
  s.pheromones.Init(static_cast<int>(s.nests.size()), std::max(1, config.targets), genome.rpd,
                    m.pheromone_threshold, /*stored_weights=*/s.argos.pheromone_refresh_ticks > 0);
  if (IsIantProfile(m.profile)) s.iant.Init(s.n, m, s.dt);
  Fill<int32_t>(s.deliveries_per_nest, static_cast<int>(s.nests.size()), 0);
  Fill<int32_t>(s.deliveries_per_minute,
                static_cast<int>((s.total_ticks + s.ticks_per_minute - 1) / s.ticks_per_minute), 0);
  Rng start_rng(MixSeed(seed, kStartStream));
  PlaceRobots(s, start_rng);
  if (m.profile != ModelProfile::kSpec && m.start_layout == StartLayout::kUniformBox &&
      !PlaceInBoxes(s, start_rng, error)) {
    return nullptr;
  }
  SetFastPathBounds(s);
  return std::unique_ptr<World>(new World(std::move(state)));
}

World::World(std::unique_ptr<WorldState> state) : state_(std::move(state)) {}
World::~World() = default;

void World::Step() {
  if (state_->m.profile == ModelProfile::kCpfaArgos) {
    ArgosStep(*state_);  // one tick loop for both steppers (WorldState::stepper)
  } else if (IsIantProfile(state_->m.profile)) {
    IantStep(*state_);
  } else if (state_->stepper == Stepper::kFast) {
    FastStep(*state_);
  } else {
    ReferenceStep(*state_);
  }
}

void World::RunToEnd() {
  while (state_->tick < state_->total_ticks) Step();
}

int64_t World::tick() const { return state_->tick; }
int64_t World::total_ticks() const { return state_->total_ticks; }
double World::seconds() const { return state_->now(); }
double World::tick_seconds() const { return state_->dt; }
int World::robot_count() const { return state_->n; }
double World::nest_radius() const { return std::sqrt(state_->nest_radius2); }
std::vector<Point> World::Nests() const { return state_->nests; }

TrialMetrics World::Metrics() const {
  const WorldState& s = *state_;
  TrialMetrics t;
  t.robot_count = s.n;
  t.length_seconds = static_cast<double>(s.tick) * s.dt;
  t.robots.resize(static_cast<size_t>(s.n));
  for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
    RobotMetrics& r = t.robots[i];
    r.collision_seconds = static_cast<double>(s.collision_ticks[i]) * s.dt;
    r.travel_seconds = static_cast<double>(s.travel_ticks[i]) * s.dt;
    r.search_seconds = static_cast<double>(s.search_ticks[i]) * s.dt;
    r.deliveries = s.deliveries[i];
    r.pickups = s.pickups[i];
    t.deliveries += r.deliveries;
    t.pickups += r.pickups;
    t.collision_seconds += r.collision_seconds;
    t.travel_seconds += r.travel_seconds;
    t.search_seconds += r.search_seconds;
  }
  t.deliveries_per_nest = s.deliveries_per_nest;
  t.deliveries_per_minute = s.deliveries_per_minute;
  return t;
}

RobotView World::Robot(int index) const {
  const WorldState& s = *state_;
  const size_t i = static_cast<size_t>(index);
  RobotView v;
  v.position = {s.x[i], s.y[i]};
  v.heading = std::atan2(s.hy[i], s.hx[i]);
  v.mode = s.mode[i];
  v.carrying = s.carrying[i] != 0;
  v.informed = s.informed[i] != 0;
  v.avoiding = s.avoid[i] != Avoid::kNone;
  v.home_nest = s.home_nest[i];
  v.return_nest = s.return_nest[i];
  v.destination = {s.dest_x[i], s.dest_y[i]};
  return v;
}

std::vector<Point> World::TargetsLeft() const {
  std::vector<Point> out;
  const TargetField& f = state_->targets;
  out.reserve(static_cast<size_t>(f.live_count()));
  for (int t = 0; t < f.size(); ++t) {
    if (f.live(t)) out.push_back(f.position(t));
  }
  return out;
}

int World::nest_count() const { return static_cast<int>(state_->nests.size()); }
int32_t World::RobotPickups(int index) const { return state_->pickups[static_cast<size_t>(index)]; }
int32_t World::RobotDeliveries(int index) const {
  return state_->deliveries[static_cast<size_t>(index)];
}
int32_t World::NestDeliveries(int nest) const {
  return state_->deliveries_per_nest[static_cast<size_t>(nest)];
}
int World::target_count() const { return state_->targets.size(); }
int World::targets_left() const { return state_->targets.live_count(); }
Point World::TargetPosition(int target) const { return state_->targets.position(target); }
bool World::TargetLive(int target) const { return state_->targets.live(target); }

std::vector<WaypointView> World::Waypoints() const {
  std::vector<WaypointView> out;
  state_->pheromones.ForEach(state_->pheromone_now(), [&](int nest, Point p, double strength) {
    out.push_back({p, strength, nest});
  });
  return out;
}

void World::PlaceRobotForTest(int index, Point position, double heading, RobotMode mode,
                              Point destination, bool carrying) {
  WorldState& s = *state_;
  const size_t i = static_cast<size_t>(index);
  s.x[i] = position.x;
  s.y[i] = position.y;
  s.hx[i] = std::cos(heading);
  s.hy[i] = std::sin(heading);
  s.mode[i] = mode;
  s.carrying[i] = carrying ? 1 : 0;
  s.avoid[i] = Avoid::kNone;
  s.informed[i] = mode == RobotMode::kDeparting ? 1 : 0;  // drive to `destination`, no PSS
  s.grid.Update(index, position.x, position.y);
  // A robot moved by hand breaks the fast stepper's distance bounds.
  s.neighbours.InvalidateAll();
  SetDestination(s, index, destination.x, destination.y);
  if (mode == RobotMode::kReturning) {
    int best = 0;
    double best_d2 = INFINITY;
    for (size_t k = 0; k < s.nests.size(); ++k) {
      const double dx = s.nests[k].x - destination.x, dy = s.nests[k].y - destination.y;
      if (dx * dx + dy * dy < best_d2) {
        best_d2 = dx * dx + dy * dy;
        best = static_cast<int>(k);
      }
    }
    s.return_nest[i] = best;
  }
}

void World::FreezeRobotForTest(int index) { state_->frozen[static_cast<size_t>(index)] = 1; }

}  // namespace forage::sim
