#include "python/evaluation.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"
#include "forage/worker/reports/trial_summary.h"
#include "forage/worker/trials/parallel_trials.h"
#include "python/config_object.h"
#include "python/genome_input.h"
#include "python/run_options.h"

namespace py = pybind11;

namespace forage::python {

namespace {

// Runs every genome on every seed with the GIL released; raises RuntimeError
// naming the first trial that failed.
std::vector<sim::TrialResult> RunGrid(const Config& config, const std::vector<sim::Genome>& genomes,
                                      const std::vector<uint64_t>& seeds, int threads) {
  std::vector<sim::TrialResult> results;
  {
    py::gil_scoped_release release;
    results = worker::RunTrialGrid(config.loaded->trial, genomes, seeds, threads);
  }
  for (size_t i = 0; i < results.size(); ++i) {
    if (!results[i].ok()) {
      throw std::runtime_error("genome " + std::to_string(i / seeds.size()) + ", trial " +
                               std::to_string(i % seeds.size()) + " (seed " +
                               std::to_string(seeds[i % seeds.size()]) +
                               ") failed: " + results[i].error);
    }
  }
  return results;
}

py::array_t<int32_t> Evaluate(const py::object& config_object, const py::object& genomes_given,
                              const py::object& trials, const py::object& seed,
                              const py::object& threads) {
  const Config& config = ConfigOf(config_object);
  const std::vector<sim::Genome> genomes = GenomesFrom(genomes_given, config.loaded->bounds);
  const std::vector<uint64_t> seeds = TrialSeeds(config, seed, trials);
  const std::vector<sim::TrialResult> results =
      RunGrid(config, genomes, seeds, ThreadCount(threads));
  py::array_t<int32_t> out(
      {static_cast<py::ssize_t>(genomes.size()), static_cast<py::ssize_t>(seeds.size())});
  int32_t* data = out.mutable_data();
  const sim::FitnessCount count = config.loaded->trial.model.fitness_count;
  for (size_t i = 0; i < results.size(); ++i) data[i] = results[i].metrics.Fitness(count);
  return out;
}

py::object Run(const py::object& config_object, const py::object& genome_given,
               const py::object& seeds_given, const py::object& trials, const py::object& threads) {
  const Config& config = ConfigOf(config_object);
  const sim::Genome genome = genome_given.is_none()
                                 ? config.loaded->genome
                                 : OneGenomeFrom(genome_given, config.loaded->bounds);
  const bool explicit_seeds = !seeds_given.is_none() && !py::isinstance<py::int_>(seeds_given);
  worker::RunReport report;
  report.trial_seeds = TrialSeeds(config, seeds_given, trials);
  report.seed = explicit_seeds ? 0 : RunSeed(config, seeds_given);
  for (const sim::TrialResult& r :
       RunGrid(config, {genome}, report.trial_seeds, ThreadCount(threads))) {
    report.trials.push_back(r.metrics);
  }
  report.build_id = proto::BuildId();
  report.setting = worker::SettingAsRun(
      config.loaded->proto, static_cast<int64_t>(report.trial_seeds.size()), report.seed);
  report.genome = proto::FromGenome(genome);
  report.config_name =
      config.loaded->proto.name().empty() ? config.source : config.loaded->proto.name();
  report.algorithm = worker::AlgorithmName(config.loaded->trial);
  py::dict doc = py::module_::import("json").attr("loads")(worker::FormatReportJson(report));
  // protobuf's JSON writes 64-bit integers as strings; Python has no need to.
  doc["seed"] = report.seed;
  if (explicit_seeds) {
    PyDict_DelItemString(doc.ptr(), "seed");
    doc["setting"].attr("pop")("seed", py::none());
  }
  py::list trial_docs = doc["trials"];
  for (size_t i = 0; i < report.trial_seeds.size(); ++i) {
    trial_docs[i]["seed"] = report.trial_seeds[i];
  }
  if (doc["setting"].contains("seed")) doc["setting"]["seed"] = report.seed;
  return doc;
}

}  // namespace

void RegisterEvaluation(py::module_& m) {
  m.def(
      "evaluate", &Evaluate, py::arg("config"), py::arg("genomes"), py::arg("trials") = py::none(),
      py::arg("seed") = py::none(), py::arg("threads") = py::none(),
      "Runs each genome for `trials` trials and returns their fitness counts.\n\n"
      "genomes: an array of shape (n, 7) or (7,) in the order of forage.GENE_NAMES, in the "
      "genes' units (forage.GENES), or a dict {gene: value} or a list of such dicts naming "
      "all seven genes. Each is checked against config.gene_bounds and for NaN before any "
      "trial runs (forage.ConfigError names the genome and gene).\n"
      "trials: trials per genome (default: the config's `trials`).\n"
      "seed: the run seed (default: the config's `seed`); trial k's seed is the one "
      "`forage-sim run --seed SEED` gives trial k, so row i holds the per-trial fitness counts of "
      "`forage-sim run --genome G_i --seed SEED --trials T` bit for bit.\n"
      "threads: threads for the genome-trial pairs (default: one per core). The GIL is "
      "released while they run.\n"
      "Returns an int32 array of shape (n, trials): the count the config's "
      "model.fitness_count names (deliveries by default); a genome's GA fitness is the mean "
      "of its row.");
  m.def("run", &Run, py::arg("config"), py::arg("genome") = py::none(),
        py::arg("seeds") = py::none(), py::arg("trials") = py::none(),
        py::arg("threads") = py::none(),
        "Runs one genome (default: the config's) and returns every figure `forage-sim run "
        "--json` reports, as a dict of the same document (schema forage.sim-run/1, "
        "docs/outputs.md), with 64-bit seeds as ints.\n\n"
        "seeds: the run seed as an int (default: the config's `seed`), giving `trials` trials "
        "(default: the config's) with forage-sim's trial seeds; or a list of trial seeds to "
        "run exactly those (the document then has no run `seed`).");
}

}  // namespace forage::python
