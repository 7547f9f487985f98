// Exports derived from a run store: the best genome as JSON (with its fitness
// and provenance) or as the ARGoS <CPFA .../> / <MPFA .../> element, and the
// history as CSV (one row per generation: statistics and that generation's
// best genome). Everything is derived from run.db; the output is a function
// of the stored run only, so two identical runs export identical bytes.
#ifndef FORAGE_MASTER_EXPORTERS_H_
#define FORAGE_MASTER_EXPORTERS_H_

#include <string>
#include <vector>

#include "forage/master/run_store.h"

namespace forage::master {

// kEvaluations: CSV, one row per stored evaluation (genes, fitness, trial sd).
enum class ExportFormat { kJson, kCsv, kArgos, kEvaluations };

// Parses "json" / "csv" / "argos" / "evaluations".
[[nodiscard]] bool ParseExportFormat(const std::string& name, ExportFormat* out);

// The export of `store` in `format`. False with *error when the run has no
// complete generation yet, or the store cannot be read.
[[nodiscard]] bool Export(RunStore& store, ExportFormat format, std::string* out,
                          std::string* error);

// The file name `evolve` writes each format to inside the run directory.
const char* DefaultExportName(ExportFormat format);

}  // namespace forage::master

#endif  // FORAGE_MASTER_EXPORTERS_H_
