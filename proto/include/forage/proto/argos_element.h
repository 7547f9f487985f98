// The genome as the <CPFA .../> or <MPFA .../> element of an ARGoS experiment
// file (the loop functions' evolvable parameters), both ways. Attributes are
// the gene table's ARGoS names in its ARGoS units (UninformedSearchVariation
// in degrees); each value is written so that reading it back gives the gene
// bit for bit.
#ifndef FORAGE_PROTO_ARGOS_ELEMENT_H_
#define FORAGE_PROTO_ARGOS_ELEMENT_H_

#include <string>
#include <string_view>

#include "forage/sim_core/genes.h"

namespace forage::proto {

// The ARGoS value of gene `index` holding `value`: the shortest decimal for
// an unscaled gene; for a scaled one (USV in degrees), the fewest digits
// (17 or more) that ParseArgosGenome, reading in extended precision, turns
// back into exactly `value`. ARGoS itself reads the nearest double.
std::string GeneToArgos(int index, double value);

// The gene value an ARGoS attribute value (a double) stands for.
double ArgosToGene(int index, double argos_value);

// The attributes of the genome, ` Name="value"` each, in gene order.
std::string ArgosGeneAttributes(const double (&genes)[sim::kGenomeSize]);

// Reads the first <CPFA ...> or <MPFA ...> element of `xml` (an experiment
// file or a fragment; comments skipped) into `genes`. False with *error (and
// *line, 1-based) when there is none, or an attribute is missing, repeated or
// not a number.
[[nodiscard]] bool ParseArgosGenome(std::string_view xml, double (&genes)[sim::kGenomeSize],
                                    std::string* error, int* line);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_ARGOS_ELEMENT_H_
