#include "forage/sim_core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "forage/sim_core/world.h"

namespace forage::sim {

namespace {

double SquaredDistance(Point a, Point b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy;
}

// Watches one world from step to step and writes what it sees into a
// Trajectory. The counters it compares are the world's own, so an event is
// seen in the step it happened, whatever the frame interval.
class Recorder {
 public:
  Recorder(const World& world, const TrialConfig& config, Trajectory* out)
      : world_(world), out_(*out) {
    const int n = world.robot_count();
    out_ = Trajectory{};
    out_.robots = n;
    out_.tick_seconds = world.tick_seconds();
    out_.total_ticks = world.total_ticks();
    out_.arena_size = config.model.arena_size;
    out_.nests = world.Nests();
    out_.nest_radius = world.nest_radius();
    out_.targets.reserve(static_cast<size_t>(world.target_count()));
    for (int t = 0; t < world.target_count(); ++t) out_.targets.push_back(world.TargetPosition(t));
    out_.target_taken_tick.assign(out_.targets.size(), -1);
    out_.waypoint_begin.push_back(0);
    pickups_.assign(static_cast<size_t>(n), 0);
    deliveries_.assign(static_cast<size_t>(n), 0);
    nest_counts_.assign(out_.nests.size(), 0);
    nest_rises_.assign(out_.nests.size(), 0);
  }

  void Frame() {
    out_.frame_ticks.push_back(world_.tick());
    for (int r = 0; r < out_.robots; ++r) {
      const RobotView v = world_.Robot(r);
      out_.x.push_back(v.position.x);
      out_.y.push_back(v.position.y);
      out_.heading.push_back(v.heading);
      out_.mode.push_back(static_cast<uint8_t>(v.mode));
      out_.carrying.push_back(v.carrying ? 1 : 0);
      out_.avoiding.push_back(v.avoiding ? 1 : 0);
      out_.informed.push_back(v.informed ? 1 : 0);
    }
    out_.targets_left.push_back(world_.targets_left());
    for (int k = 0; k < world_.nest_count(); ++k) {
      out_.nest_deliveries.push_back(world_.NestDeliveries(k));
    }
    for (const WaypointView& w : world_.Waypoints()) {
      out_.waypoint_x.push_back(w.position.x);
      out_.waypoint_y.push_back(w.position.y);
      out_.waypoint_strength.push_back(w.strength);
      out_.waypoint_nest.push_back(w.nest);
    }
    out_.waypoint_begin.push_back(static_cast<int64_t>(out_.waypoint_x.size()));
  }

  // Records the events of the step that just ended.
  void Events() {
    const size_t first_pickup = out_.events.size();
    bool any_pickup = false;
    for (int r = 0; r < out_.robots; ++r) {
      const size_t i = static_cast<size_t>(r);
      for (int32_t c = world_.RobotPickups(r); pickups_[i] < c; ++pickups_[i]) {
        out_.events.push_back(Event(r, TrajectoryEventKind::kPickup));
        any_pickup = true;
      }
    }
    if (any_pickup) MatchPickedTargets(first_pickup);
    bool any_delivery = false;
    for (int r = 0; r < out_.robots; ++r) {
      any_delivery =
          any_delivery || world_.RobotDeliveries(r) != deliveries_[static_cast<size_t>(r)];
    }
    if (any_delivery) RecordDeliveries();
  }

 private:
  TrajectoryEvent Event(int robot, TrajectoryEventKind kind) const {
    TrajectoryEvent e;
    e.tick = world_.tick();
    e.robot = robot;
    e.kind = kind;
    e.position = world_.Robot(robot).position;
    return e;
  }

  // Gives each target that vanished this step to the nearest of this step's
  // picking robots that has none yet (in target order), so that two pickups
  // in one step each name a target.
  void MatchPickedTargets(size_t first_pickup) {
    for (int t = 0; t < static_cast<int>(out_.targets.size()); ++t) {
      const size_t ti = static_cast<size_t>(t);
      if (out_.target_taken_tick[ti] >= 0 || world_.TargetLive(t)) continue;
      out_.target_taken_tick[ti] = world_.tick();
      TrajectoryEvent* nearest = nullptr;
      double best = std::numeric_limits<double>::infinity();
      for (size_t e = first_pickup; e < out_.events.size(); ++e) {
        TrajectoryEvent& pickup = out_.events[e];
        const double d2 = SquaredDistance(pickup.position, out_.targets[ti]);
        if (pickup.target < 0 && d2 < best) {
          best = d2;
          nearest = &pickup;
        }
      }
      if (nearest != nullptr) nearest->target = t;
    }
  }

  // A delivering robot's nest is the nearest nest whose count rose this step.
  void RecordDeliveries() {
    for (size_t k = 0; k < nest_counts_.size(); ++k) {
      const int32_t now = world_.NestDeliveries(static_cast<int>(k));
      nest_rises_[k] = now - nest_counts_[k];
      nest_counts_[k] = now;
    }
    for (int r = 0; r < out_.robots; ++r) {
      const size_t i = static_cast<size_t>(r);
      for (int32_t c = world_.RobotDeliveries(r); deliveries_[i] < c; ++deliveries_[i]) {
        TrajectoryEvent e = Event(r, TrajectoryEventKind::kDelivery);
        double best = std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < nest_rises_.size(); ++k) {
          const double d2 = SquaredDistance(e.position, out_.nests[k]);
          if (nest_rises_[k] > 0 && d2 < best) {
            best = d2;
            e.nest = static_cast<int32_t>(k);
          }
        }
        if (e.nest >= 0) --nest_rises_[static_cast<size_t>(e.nest)];
        out_.events.push_back(e);
      }
    }
  }

  const World& world_;
  Trajectory& out_;
  std::vector<int32_t> pickups_, deliveries_;  // per robot, as last seen
  std::vector<int32_t> nest_counts_, nest_rises_;
};

}  // namespace

int64_t FrameIntervalTicks(double seconds, int ticks_per_second) {
  const double tick = 1.0 / ticks_per_second;
  if (!std::isfinite(seconds) || seconds < tick * (1 - 1e-9)) return 0;
  // Capped far beyond any trial's length (kMaxTicks), so the rounding cannot overflow.
  return std::max<int64_t>(1, std::llround(std::min(seconds / tick, 1e15)));
}

bool RecordTrial(const TrialConfig& config, const Genome& genome, uint64_t seed,
                 int64_t every_ticks, Trajectory* out, std::string* error) {
  if (every_ticks < 1) {
    *error =
        "the frame interval must be at least one tick (got " + std::to_string(every_ticks) + ")";
    return false;
  }
  std::unique_ptr<World> world = World::Create(config, genome, seed, error);
  if (!world) return false;
  Recorder recorder(*world, config, out);
  recorder.Frame();
  while (world->tick() < world->total_ticks()) {
    world->Step();
    recorder.Events();
    if (world->tick() % every_ticks == 0 || world->tick() == world->total_ticks()) {
      recorder.Frame();
    }
  }
  out->metrics = world->Metrics();
  return true;
}

}  // namespace forage::sim
