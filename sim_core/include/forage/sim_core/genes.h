// The seven evolved parameters of the CPFA and the MPFA: name, units, bounds,
// default and ARGoS attribute of each, in genome order. Generated from the one
// table sim_core/genes.json at configure time; everything else that names or
// bounds a gene (the Genome struct's defaults, GenomeBounds, the proto
// conversion, the exports, the Python scripts) derives from it or is tested
// against it.
#ifndef FORAGE_SIM_CORE_GENES_H_
#define FORAGE_SIM_CORE_GENES_H_

namespace forage::sim {

inline constexpr int kGenomeSize = 7;

struct GeneInfo {
  const char* name;             // config and JSON key: "pss"
  const char* label;            // its abbreviation: "PSS"
  const char* title;            // a few words: "switch to searching"
  const char* description;      // one sentence
  const char* unit;             // the unit the simulator uses: "rad", "per second", ...
  const char* argos_attribute;  // its attribute in ARGoS CPFA/MPFA experiment files
  const char* argos_unit;       // the attribute's unit when it differs ("deg"), else ""
  double default_value;         // the CPFA-ARGoS example genome's value
  double lower, upper;          // the GA's bounds
  double argos_scale;           // value in ARGoS = value x argos_scale
};

inline constexpr GeneInfo kGenes[kGenomeSize] = {
#include "forage/sim_core/genes.inc"
};

// Index of the gene named `name` in genome order, or -1.
constexpr int GeneIndex(const char* name) {
  for (int i = 0; i < kGenomeSize; ++i) {
    const char* a = kGenes[i].name;
    const char* b = name;
    while (*a != '\0' && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == *b) return i;
  }
  return -1;
}

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_GENES_H_
