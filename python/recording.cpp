#include "python/recording.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "forage/proto/protocol.h"
#include "forage/sim_core/trajectory.h"
#include "forage/worker/reports/trajectory_file.h"
#include "forage/worker/trials/parallel_trials.h"
#include "python/config_object.h"
#include "python/genome_input.h"
#include "python/run_options.h"

namespace py = pybind11;

namespace forage::python {

namespace {

// `array` as numpy sees it: an ndarray, or a Python scalar for a 0-d array.
py::object ToNumpy(const worker::NamedArray& array) {
  py::object numpy = py::module_::import("numpy");
  py::bytes bytes(array.bytes.data(), array.bytes.size());
  py::object values = numpy.attr("frombuffer")(bytes, py::str(array.dtype));
  if (array.shape.empty()) return values.attr("item")(0);
  py::tuple shape(array.shape.size());
  for (size_t i = 0; i < array.shape.size(); ++i) shape[i] = array.shape[i];
  return values.attr("reshape")(shape).attr("copy")();
}

int64_t FrameTicks(const Config& config, const py::handle& every) {
  const int tps = config.loaded->trial.model.ticks_per_second;
  const double seconds = every.is_none() ? 1.0 : every.cast<double>();
  const int64_t ticks = sim::FrameIntervalTicks(seconds, tps);
  if (ticks == 0) {
    throw py::value_error("every: the frame interval must be at least one tick (" +
                          py::repr(py::float_(1.0 / tps)).cast<std::string>() + " s; got " +
                          py::repr(every).cast<std::string>() + ")");
  }
  return ticks;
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
  out["schema"] = worker::kTrajectorySchema;
  out["seed"] = run_seed;
  out["trial"] = trial;
  out["trial_seed"] = trial_seed;
  out["genome"] = GenomeDict(genome);
  for (const worker::NamedArray& array : worker::TrajectoryArrays(t)) {
    out[py::str(array.name)] = ToNumpy(array);
  }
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
