// Exports derived from a run store: the best genome as JSON (with its fitness
// and provenance), as ARGoS loop functions or a whole ARGoS experiment file,
// the history as CSV (one row per generation: statistics and that
// generation's best genome) and every evaluation as CSV (docs/outputs.md). Everything is derived
// from run.db; the output is a function of the stored run only, so two identical runs export
// identical bytes.
#ifndef FORAGE_MASTER_OUTPUT_EXPORTERS_H_
#define FORAGE_MASTER_OUTPUT_EXPORTERS_H_

#include <string>
#include <vector>

#include "forage/master/store/run_store.h"

namespace forage::master {

// kArgos: the best genome and its setting as CPFA-ARGoS's <loop_functions>
// element (or another ARGoS form, ExportStyle); kArgosExperiment: a whole
// CPFA-ARGoS experiment file for the setting; kEvaluations: CSV, one row per
// stored evaluation (genes, fitness, trial sd); kTrials: CSV, one row per
// trial of every stored evaluation.
enum class ExportFormat { kJson, kCsv, kArgos, kArgosExperiment, kEvaluations, kTrials };

// The ARGoS code an `argos` export is for.
enum class ArgosElement {
  kCpfaArgos,  // CPFA-ARGoS: <loop_functions> with <CPFA> and <settings> (NestPosition_i for MPFA)
  kIantMpfa,   // iAnt-ARGoS's MPFA code: the <MPFA .../> element of the seven genes
};

struct ExportStyle {
  ArgosElement argos_element = ArgosElement::kCpfaArgos;
};

// Parses "json" / "csv" / "argos" / "argos-experiment" / "evaluations" / "trials".
[[nodiscard]] bool ParseExportFormat(const std::string& name, ExportFormat* out);

// The export of `store` in `format`. False with *error when the run has no
// complete generation yet, or the store cannot be read.
[[nodiscard]] bool Export(RunStore& store, ExportFormat format, const ExportStyle& style,
                          std::string* out, std::string* error);

// The file name `evolve` writes each format to inside the run directory.
const char* DefaultExportName(ExportFormat format);

}  // namespace forage::master

#endif  // FORAGE_MASTER_OUTPUT_EXPORTERS_H_
