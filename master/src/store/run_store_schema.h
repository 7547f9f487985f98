// The run store's schema (tables, version, application id) and its files,
// shared by the code that makes and opens a store (run_store_open.cpp) and
// the code that reads and writes its rows (run_store.cpp). Private to
// master/src/store.
#ifndef FORAGE_MASTER_STORE_RUN_STORE_SCHEMA_H_
#define FORAGE_MASTER_STORE_RUN_STORE_SCHEMA_H_

#include <sqlite3.h>

#include <filesystem>
#include <string>

#include "forage/sim_core/config.h"
#include "run_store_tables.h"

namespace forage::master {

// 'FRGE': marks an SQLite file as a forage run store (PRAGMA application_id).
inline constexpr int kApplicationId = 0x46524745;
// 2: a digest column in both tables; 3: the validations table. A version 1
// store is upgraded to version 2 when a master opens it to write, and read as
// it is otherwise. A version 2 store stays one: its run was made without a
// validation step and keeps none (validation.h).
inline constexpr int kSchemaVersion = 3;
inline constexpr int kDigestsVersion = 2;
// How long a statement waits for a lock another process holds.
inline constexpr int kBusyTimeoutMs = 5000;

// A primary result code that says another process was changing the store
// (the master, its WAL index), not that the store is damaged: worth a retry.
inline bool BusyWithAnother(int code) {
  return code == SQLITE_BUSY || code == SQLITE_LOCKED || code == SQLITE_READONLY ||
         code == SQLITE_PROTOCOL;
}
static_assert(sim::kGenomeSize == 7, "EvaluationRecord::gene_columns has seven genes");

inline constexpr char kSchema[] = R"sql(
CREATE TABLE run (
  key   TEXT PRIMARY KEY,
  value BLOB NOT NULL
);
CREATE TABLE evaluations (
  generation INTEGER NOT NULL,
  individual INTEGER NOT NULL,
  genome     BLOB NOT NULL,
  fitness    REAL NOT NULL,
  trials     BLOB NOT NULL,
  worker     TEXT NOT NULL,
  seconds    REAL NOT NULL@GENES@,  -- pss ... rpd: the genome's genes, for SQL readers
  digest     TEXT NOT NULL,  -- BLAKE2b-256 of the run id and every column but worker, seconds,
                             -- and the gene columns (which verify checks against the genome)
  PRIMARY KEY (generation, individual)
);
CREATE TABLE generations (
  generation             INTEGER PRIMARY KEY,
  best                   REAL NOT NULL,
  mean                   REAL NOT NULL,
  worst                  REAL NOT NULL,
  sd                     REAL NOT NULL,
  diversity              REAL NOT NULL,
  best_individual        INTEGER NOT NULL,
  best_genome            BLOB NOT NULL,
  best_so_far            REAL NOT NULL,
  best_so_far_generation INTEGER NOT NULL,
  best_so_far_genome     BLOB NOT NULL,
  stop_reason            TEXT NOT NULL,
  checkpoint             BLOB NOT NULL,
  digest                 TEXT NOT NULL  -- BLAKE2b-256 of the run id and every other column
);
)sql";

// The validation of the run's best genomes on fresh placements: one row per
// candidate, keyed by the evaluation it was chosen from, with the columns of
// an evaluation (fitness: the mean fitness count over the validation trials).
inline constexpr char kValidationsSchema[] = R"sql(
CREATE TABLE validations (
  generation INTEGER NOT NULL,  -- the candidate's evaluation in the run
  individual INTEGER NOT NULL,
  genome     BLOB NOT NULL,
  fitness    REAL NOT NULL,
  trials     BLOB NOT NULL,
  worker     TEXT NOT NULL,
  seconds    REAL NOT NULL@GENES@,
  digest     TEXT NOT NULL,
  PRIMARY KEY (generation, individual)
);
)sql";

inline std::string WithGenes(std::string ddl) {
  const std::string mark = "@GENES@";
  ddl.replace(ddl.find(mark), mark.size(), GeneColumnsDdl());
  return ddl;
}

// The whole schema: the tables above with the evaluations' gene columns,
// and the views for SQL readers.
inline std::string SchemaDdl() {
  return WithGenes(kSchema) + WithGenes(kValidationsSchema) + ViewsDdl();
}

inline std::string DbPath(const std::string& dir) {
  return (std::filesystem::path(dir) / "run.db").string();
}

// Removes run.db and SQLite's WAL and shared-memory files beside it.
inline void RemoveStoreFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

}  // namespace forage::master

#endif  // FORAGE_MASTER_STORE_RUN_STORE_SCHEMA_H_
