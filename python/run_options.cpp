#include "python/run_options.h"

#include <string>

#include "forage/proto/protocol.h"
#include "forage/worker/trials/parallel_trials.h"

namespace py = pybind11;

namespace forage::python {

namespace {

uint64_t SeedValue(const py::handle& value, const std::string& what) {
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value)) {
    throw py::type_error(what + ": expected an int");
  }
  // Python ints are unbounded: compare before converting.
  if (value < py::int_(0) || value > py::int_(UINT64_MAX)) {
    throw py::value_error(what + ": must be within 0 .. 2^64 - 1 (got " +
                          py::str(value).cast<std::string>() + ")");
  }
  return value.cast<uint64_t>();
}

int64_t TrialCount(const Config& config, const py::handle& trials) {
  if (trials.is_none()) return config.loaded->proto.trials();
  if (!py::isinstance<py::int_>(trials) || py::isinstance<py::bool_>(trials)) {
    throw py::type_error("trials: expected an int");
  }
  if (trials < py::int_(1) || trials > py::int_(proto::kMaxTrialsPerTask)) {
    throw py::value_error("trials: must be within 1 .. " +
                          std::to_string(proto::kMaxTrialsPerTask) + " (got " +
                          py::str(trials).cast<std::string>() + ")");
  }
  return trials.cast<int64_t>();
}

}  // namespace

uint64_t RunSeed(const Config& config, const py::handle& seed) {
  return seed.is_none() ? config.loaded->proto.seed() : SeedValue(seed, "seed");
}

std::vector<uint64_t> TrialSeeds(const Config& config, const py::handle& seeds,
                                 const py::handle& trials) {
  if (seeds.is_none() || py::isinstance<py::int_>(seeds)) {
    return worker::EvaluationSeeds(RunSeed(config, seeds), TrialCount(config, trials));
  }
  if (!py::isinstance<py::sequence>(seeds) || py::isinstance<py::str>(seeds)) {
    throw py::type_error("seeds: expected a run seed (int) or a list of trial seeds");
  }
  std::vector<uint64_t> out;
  const py::sequence items = seeds.cast<py::sequence>();
  for (size_t i = 0; i < items.size(); ++i) {
    out.push_back(SeedValue(items[i], "seeds[" + std::to_string(i) + "]"));
  }
  if (out.empty() || out.size() > static_cast<size_t>(proto::kMaxTrialsPerTask)) {
    throw py::value_error("seeds: give 1 .. " + std::to_string(proto::kMaxTrialsPerTask) +
                          " trial seeds (got " + std::to_string(out.size()) + ")");
  }
  if (!trials.is_none() && TrialCount(config, trials) != static_cast<int64_t>(out.size())) {
    throw py::value_error("trials: " + py::str(trials).cast<std::string>() + " trials but " +
                          std::to_string(out.size()) + " trial seeds; give one or the other");
  }
  return out;
}

int ThreadCount(const py::handle& threads) {
  if (threads.is_none()) return 0;
  if (!py::isinstance<py::int_>(threads) || py::isinstance<py::bool_>(threads)) {
    throw py::type_error("threads: expected an int");
  }
  if (threads < py::int_(1) || threads > py::int_(1024)) {
    throw py::value_error("threads: must be within 1 .. 1024 (got " +
                          py::str(threads).cast<std::string>() + ")");
  }
  return threads.cast<int>();
}

}  // namespace forage::python
