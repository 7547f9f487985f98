#include "python/recording.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "forage/proto/protocol.h"
#include "forage/sim_core/trajectory.h"
#include "forage/worker/parallel_trials.h"
#include "python/config_object.h"
#include "python/genome_input.h"
#include "python/run_options.h"

namespace py = pybind11;

namespace forage::python {

namespace {

// A copy of `values` as an array of `shape` (whose product is values.size()).
template <typename T>
py::array_t<T> ToArray(const std::vector<T>& values, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::array_t<double> PointArray(const std::vector<sim::Point>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  double* data = out.mutable_data();
  for (size_t i = 0; i < points.size(); ++i) {
    data[2 * i] = points[i].x;
    data[2 * i + 1] = points[i].y;
  }
  return out;
}

int64_t FrameTicks(const Config& config, const py::handle& every) {
  const double tick = 1.0 / config.loaded->trial.model.ticks_per_second;
  if (every.is_none()) return std::max<int64_t>(1, std::llround(1.0 / tick));
  const double seconds = every.cast<double>();
  if (!std::isfinite(seconds) || seconds < tick * (1 - 1e-9)) {
    throw py::value_error("every: the frame interval must be at least one tick (" +
                          py::repr(py::float_(tick)).cast<std::string>() + " s; got " +
                          py::repr(every).cast<std::string>() + ")");
  }
  return std::max<int64_t>(1, std::llround(seconds / tick));
}

void AddFrames(const sim::Trajectory& t, py::dict& out) {
  const auto frames = static_cast<py::ssize_t>(t.frame_count());
  const auto robots = static_cast<py::ssize_t>(t.robots);
  out["tick"] = ToArray(t.frame_ticks, {frames});
  std::vector<double> seconds;
  for (int64_t tick : t.frame_ticks) seconds.push_back(static_cast<double>(tick) * t.tick_seconds);
  out["time"] = ToArray(seconds, {frames});
  out["x"] = ToArray(t.x, {frames, robots});
  out["y"] = ToArray(t.y, {frames, robots});
  out["heading"] = ToArray(t.heading, {frames, robots});
  out["state"] = ToArray(t.mode, {frames, robots});
  out["carrying"] = ToArray(t.carrying, {frames, robots}).attr("astype")("bool");
  out["avoiding"] = ToArray(t.avoiding, {frames, robots}).attr("astype")("bool");
  out["informed"] = ToArray(t.informed, {frames, robots}).attr("astype")("bool");
  out["targets_left"] = ToArray(t.targets_left, {frames});
  out["deliveries_per_nest"] =
      ToArray(t.nest_deliveries, {frames, static_cast<py::ssize_t>(t.nests.size())});
  out["waypoint_begin"] = ToArray(t.waypoint_begin, {frames + 1});
  const auto waypoints = static_cast<py::ssize_t>(t.waypoint_x.size());
  out["waypoint_x"] = ToArray(t.waypoint_x, {waypoints});
  out["waypoint_y"] = ToArray(t.waypoint_y, {waypoints});
  out["waypoint_strength"] = ToArray(t.waypoint_strength, {waypoints});
  out["waypoint_nest"] = ToArray(t.waypoint_nest, {waypoints});
}

void AddEvents(const sim::Trajectory& t, py::dict& out) {
  std::vector<int64_t> tick;
  std::vector<int32_t> robot, target, nest;
  std::vector<uint8_t> kind;
  std::vector<double> x, y;
  for (const sim::TrajectoryEvent& e : t.events) {
    tick.push_back(e.tick);
    robot.push_back(e.robot);
    kind.push_back(static_cast<uint8_t>(e.kind));
    target.push_back(e.target);
    nest.push_back(e.nest);
    x.push_back(e.position.x);
    y.push_back(e.position.y);
  }
  const auto n = static_cast<py::ssize_t>(t.events.size());
  out["event_tick"] = ToArray(tick, {n});
  out["event_robot"] = ToArray(robot, {n});
  out["event_kind"] = ToArray(kind, {n});
  out["event_target"] = ToArray(target, {n});
  out["event_nest"] = ToArray(nest, {n});
  out["event_x"] = ToArray(x, {n});
  out["event_y"] = ToArray(y, {n});
}

py::dict Record(const py::object& config_object, const py::object& genome_given,
                const py::object& seed, int trial, const py::object& every) {
  const Config& config = ConfigOf(config_object);
  const sim::Genome genome = genome_given.is_none()
                                 ? config.loaded->genome
                                 : OneGenomeFrom(genome_given, config.loaded->bounds);
  if (trial < 0 || trial >= proto::kMaxTrialsPerTask) {
    throw py::value_error("trial: must be within 0 .. " +
                          std::to_string(proto::kMaxTrialsPerTask - 1) + " (got " +
                          std::to_string(trial) + ")");
  }
  const uint64_t run_seed = RunSeed(config, seed);
  const uint64_t trial_seed = worker::EvaluationSeeds(run_seed, trial + 1).back();
  const int64_t every_ticks = FrameTicks(config, every);
  sim::Trajectory t;
  std::string error;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = sim::RecordTrial(config.loaded->trial, genome, trial_seed, every_ticks, &t, &error);
  }
  if (!ok) throw std::runtime_error("trial " + std::to_string(trial) + " failed: " + error);
  py::dict out;
  out["schema"] = "forage.trajectory/1";
  out["seed"] = run_seed;
  out["trial"] = trial;
  out["trial_seed"] = trial_seed;
  out["genome"] = GenomeDict(genome);
  out["robots"] = t.robots;
  out["tick_seconds"] = t.tick_seconds;
  out["total_ticks"] = t.total_ticks;
  out["arena_size"] = t.arena_size;
  out["nests"] = PointArray(t.nests);
  out["nest_radius"] = t.nest_radius;
  out["targets"] = PointArray(t.targets);
  out["target_taken_tick"] =
      ToArray(t.target_taken_tick, {static_cast<py::ssize_t>(t.target_taken_tick.size())});
  AddFrames(t, out);
  AddEvents(t, out);
  out["deliveries"] = t.metrics.deliveries;
  out["pickups"] = t.metrics.pickups;
  out["fitness"] = t.metrics.Fitness(config.loaded->trial.model.fitness_count);
  return out;
}

}  // namespace

void RegisterRecording(py::module_& m) {
  m.def("record", &Record, py::arg("config"), py::arg("genome") = py::none(),
        py::arg("seed") = py::none(), py::arg("trial") = 0, py::arg("every") = py::none(),
        "Runs trial `trial` of run seed `seed` (default: the config's; the same trial as "
        "forage.run(config, genome, seed)['trials'][trial]) and returns its history as a dict "
        "of numpy arrays (docs/python.md lists every key with its units).\n\n"
        "every: seconds between frames (default 1 s; at least one tick). Frames are the "
        "state after tick[f] steps, from tick 0 to the last tick; pickups and deliveries are "
        "events at the tick they happened, whatever the frame interval.");
}

}  // namespace forage::python
