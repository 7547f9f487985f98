// The Python module `forage` (docs/python.md): configs, evaluations, runs
// and recorded trials of this build's simulator, and its gene table.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "forage/proto/protocol.h"
#include "forage/sim_core/genes.h"
#include "python/config_object.h"
#include "python/evaluation.h"
#include "python/recording.h"

namespace py = pybind11;

namespace {

py::list GeneTable() {
  py::list genes;
  for (const forage::sim::GeneInfo& g : forage::sim::kGenes) {
    py::dict gene;
    gene["name"] = g.name;
    gene["label"] = g.label;
    gene["title"] = g.title;
    gene["description"] = g.description;
    gene["unit"] = g.unit;
    gene["argos_attribute"] = g.argos_attribute;
    gene["argos_unit"] = g.argos_unit;
    gene["default"] = g.default_value;
    gene["lower"] = g.lower;
    gene["upper"] = g.upper;
    gene["argos_scale"] = g.argos_scale;
    genes.append(gene);
  }
  return genes;
}

}  // namespace

PYBIND11_MODULE(forage, m) {
  m.doc() =
      "forage: evolve and evaluate CPFA / MPFA swarm foraging genomes (docs/python.md).\n\n"
      "  config = forage.load_config('configs/demo.textproto', set={'robots': 8})\n"
      "  counts = forage.evaluate(config, genomes)          # (n, trials) int32\n"
      "  report = forage.run(config, genome, seeds=1)       # forage-sim run --json, as a dict\n"
      "  trial = forage.record(config, genome, every=1.0)   # one trial's history as arrays\n";
  m.attr("GENES") = GeneTable();
  py::list names;
  for (const forage::sim::GeneInfo& g : forage::sim::kGenes) names.append(g.name);
  m.attr("GENE_NAMES") = py::tuple(names);
  m.attr("BUILD_ID") = forage::proto::BuildId();
  forage::python::RegisterConfig(m);
  forage::python::RegisterEvaluation(m);
  forage::python::RegisterRecording(m);
}
