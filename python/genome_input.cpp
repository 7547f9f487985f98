#include "python/genome_input.h"

#include <pybind11/numpy.h>

#include <string>

#include "forage/common/cli.h"
#include "forage/proto/config_loader.h"
#include "forage/sim_core/genes.h"
#include "python/config_object.h"

namespace py = pybind11;

namespace forage::python {

namespace {

std::vector<std::string> GeneNames() {
  std::vector<std::string> names;
  for (const sim::GeneInfo& g : sim::kGenes) names.push_back(g.name);
  return names;
}

// A dict must name every gene exactly once: a genome that silently takes a
// default for a gene its author forgot is a wrong experiment.
sim::Genome GenomeFromDict(const py::dict& genes, const std::string& where,
                           std::vector<proto::ConfigError>* errors) {
  double values[sim::kGenomeSize];
  bool seen[sim::kGenomeSize] = {};
  for (auto item : genes) {
    const std::string name = py::str(item.first).cast<std::string>();
    const int index = sim::GeneIndex(name.c_str());
    if (index < 0) {
      const std::string near = cli::ClosestMatch(name, GeneNames());
      errors->push_back({"", 0, 0, where + "." + name,
                         "unknown gene" + (near.empty() ? "" : " (did you mean '" + near + "'?)")});
      continue;
    }
    try {
      values[index] = item.second.cast<double>();
      seen[index] = true;
    } catch (const py::cast_error&) {
      errors->push_back({"", 0, 0, where + "." + name, "must be a number"});
    }
  }
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    if (!seen[i] && !genes.contains(sim::kGenes[i].name)) {
      errors->push_back({"", 0, 0, where + "." + sim::kGenes[i].name,
                         "missing: a genome names all seven genes (forage.GENE_NAMES)"});
      values[i] = 0.0;
    }
  }
  return sim::GenomeFromArray(values);
}

void CheckBounds(const sim::Genome& genome, const sim::GenomeBounds& bounds,
                 const std::string& where, std::vector<proto::ConfigError>* errors) {
  for (const sim::ConfigProblem& p : sim::Validate(genome, bounds)) {
    errors->push_back({"", 0, 0, where + "." + p.field, p.message});
  }
}

std::vector<sim::Genome> GenomesFromArray(const py::handle& given, bool* one_row) {
  auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(given);
  if (!array) throw py::type_error("genomes: expected an array of numbers");
  const auto shape_of = [&] {
    std::string s = "(";
    for (py::ssize_t d = 0; d < array.ndim(); ++d) {
      s += (d > 0 ? ", " : "") + std::to_string(array.shape(d));
    }
    return s + (array.ndim() == 1 ? ",)" : ")");
  };
  *one_row = array.ndim() == 1;
  if (!((array.ndim() == 2 && array.shape(1) == sim::kGenomeSize) ||
        (array.ndim() == 1 && array.shape(0) == sim::kGenomeSize))) {
    throw py::value_error(
        "genomes: expected shape (n, 7) or (7,), the genes in the order of "
        "forage.GENE_NAMES (got " +
        shape_of() + ")");
  }
  const py::ssize_t rows = array.ndim() == 2 ? array.shape(0) : 1;
  std::vector<sim::Genome> genomes;
  genomes.reserve(static_cast<size_t>(rows));
  const double* data = array.data();
  for (py::ssize_t r = 0; r < rows; ++r) {
    genomes.push_back(sim::GenomeFromArray(data + r * sim::kGenomeSize));
  }
  return genomes;
}

}  // namespace

std::vector<sim::Genome> GenomesFrom(const py::handle& given, const sim::GenomeBounds& bounds) {
  std::vector<sim::Genome> genomes;
  std::vector<proto::ConfigError> errors;
  bool one = false;
  if (py::isinstance<py::dict>(given)) {
    genomes.push_back(GenomeFromDict(given.cast<py::dict>(), "genome", &errors));
    one = true;
  } else if (py::isinstance<py::list>(given) || py::isinstance<py::tuple>(given)) {
    const py::sequence items = given.cast<py::sequence>();
    if (items.size() > 0 && py::isinstance<py::dict>(items[0])) {
      for (size_t i = 0; i < items.size(); ++i) {
        if (!py::isinstance<py::dict>(items[i])) {
          throw py::type_error("genomes[" + std::to_string(i) +
                               "]: expected a dict like the others");
        }
        genomes.push_back(GenomeFromDict(items[i].cast<py::dict>(),
                                         "genomes[" + std::to_string(i) + "]", &errors));
      }
    } else {
      genomes = GenomesFromArray(given, &one);
    }
  } else {
    genomes = GenomesFromArray(given, &one);
  }
  if (errors.empty()) {
    for (size_t i = 0; i < genomes.size(); ++i) {
      CheckBounds(genomes[i], bounds, one ? "genome" : "genomes[" + std::to_string(i) + "]",
                  &errors);
    }
  }
  if (!errors.empty()) RaiseConfigError(errors);
  return genomes;
}

sim::Genome OneGenomeFrom(const py::handle& given, const sim::GenomeBounds& bounds) {
  std::vector<sim::Genome> genomes = GenomesFrom(given, bounds);
  if (genomes.size() != 1) {
    throw py::value_error("expected one genome (7 genes or a dict), got " +
                          std::to_string(genomes.size()));
  }
  return genomes[0];
}

py::dict GenomeDict(const sim::Genome& genome) {
  double genes[sim::kGenomeSize];
  sim::GenomeToArray(genome, genes);
  py::dict out;
  for (int i = 0; i < sim::kGenomeSize; ++i) out[py::str(sim::kGenes[i].name)] = genes[i];
  return out;
}

}  // namespace forage::python
