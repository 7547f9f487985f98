// Genomes given from Python: an array of n x 7 genes (or one row of 7) in the
// gene table's order, a dict {gene: value} or a list of such dicts. Every
// genome is checked against the config's gene bounds and for NaN, as
// --genome files are, before any trial runs.
#ifndef FORAGE_PYTHON_GENOME_INPUT_H_
#define FORAGE_PYTHON_GENOME_INPUT_H_

#include <pybind11/pybind11.h>

#include <vector>

#include "forage/sim_core/config.h"

namespace forage::python {

// The genomes of `given`; raises forage.ConfigError naming the genome and
// gene of every problem ("genomes[3].usv"), or TypeError for a shape or type
// that is not a genome.
std::vector<sim::Genome> GenomesFrom(const pybind11::handle& given,
                                     const sim::GenomeBounds& bounds);

// Exactly one genome (an array of 7 genes or a dict).
sim::Genome OneGenomeFrom(const pybind11::handle& given, const sim::GenomeBounds& bounds);

// A genome as {gene: value}.
pybind11::dict GenomeDict(const sim::Genome& genome);

}  // namespace forage::python

#endif  // FORAGE_PYTHON_GENOME_INPUT_H_
