// The parts of the run store's schema that are there for SQL readers
// (pandas.read_sql, R's DBI, the sqlite3 shell), not for forage itself: the
// genes of every evaluation as REAL columns, and views of the run's
// metadata and of each generation with its best genome's genes. Derived from
// the gene table, so they follow it.
#ifndef FORAGE_MASTER_SRC_RUN_STORE_TABLES_H_
#define FORAGE_MASTER_SRC_RUN_STORE_TABLES_H_

#include <string>

#include "forage/sim_core/genes.h"

namespace forage::master {

// ", pss REAL NOT NULL, prn REAL NOT NULL, ..." for the evaluations table.
inline std::string GeneColumnsDdl() {
  std::string ddl;
  for (const sim::GeneInfo& g : sim::kGenes)
    ddl += std::string(",\n  ") + g.name + " REAL NOT NULL";
  return ddl;
}

// "pss, prn, ..." (with `prefix` before each name).
inline std::string GeneColumnList(const std::string& prefix = "") {
  std::string list;
  for (const sim::GeneInfo& g : sim::kGenes) {
    list += (list.empty() ? "" : ", ") + prefix + g.name;
  }
  return list;
}

// The views: run_info (one row: the run's identity, typed; the seed as TEXT,
// a uint64 may exceed SQLite's INTEGER) and generation_summary (one row per
// complete generation: its statistics and its best genome's genes).
inline std::string ViewsDdl() {
  std::string run_info = "CREATE VIEW run_info AS SELECT";
  const char* keys[] = {"run_id",      "config_name", "seed",         "build_id",
                        "created_utc", "config_text", "fitness_count"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i) {
    run_info += std::string(i ? "," : "") +
                "\n  (SELECT CAST(value AS TEXT) FROM run WHERE key = '" + keys[i] + "') AS " +
                keys[i];
  }
  run_info += ";\n";
  return run_info +
         "CREATE VIEW generation_summary AS SELECT g.generation, g.best, g.mean, g.worst, g.sd, "
         "g.diversity, g.best_individual, g.best_so_far, g.best_so_far_generation, "
         "g.stop_reason, " +
         GeneColumnList("e.") +
         "\n  FROM generations g JOIN evaluations e ON e.generation = g.generation AND "
         "e.individual = g.best_individual;\n";
}

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_RUN_STORE_TABLES_H_
