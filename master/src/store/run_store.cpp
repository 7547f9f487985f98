#include "forage/master/store/run_store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>

#include "forage/proto/convert.h"
#include "forage/sim_core/rng.h"
#include "row_digest.h"
#include "run_store_schema.h"
#include "run_store_tables.h"
#include "sqlite_statement.h"

namespace forage::master {

namespace {

// `table` is evaluations or validations: a row moved from one to the other
// does not match its digest.
std::string EvaluationDigest(const std::string& run_id, const EvaluationRecord& r,
                             const std::string& table = "evaluations") {
  return RowDigest(table == "evaluations" ? "forage evaluation row 1" : "forage validation row 1")
      .Add(run_id)
      .Add(static_cast<int64_t>(r.generation))
      .Add(static_cast<int64_t>(r.individual))
      .Add(r.genome)
      .Add(r.fitness)
      .Add(r.trials)
      .Hex();
}

std::string GenerationDigest(const std::string& run_id, const GenerationRecord& r) {
  return RowDigest("forage generation row 1")
      .Add(run_id)
      .Add(static_cast<int64_t>(r.generation))
      .Add(r.best)
      .Add(r.mean)
      .Add(r.worst)
      .Add(r.sd)
      .Add(r.diversity)
      .Add(static_cast<int64_t>(r.best_individual))
      .Add(r.best_genome)
      .Add(r.best_so_far)
      .Add(static_cast<int64_t>(r.best_so_far_generation))
      .Add(r.best_so_far_genome)
      .Add(r.stop_reason)
      .Add(r.checkpoint)
      .Hex();
}

std::string EvaluationName(const EvaluationRecord& r) {
  return "the evaluation of generation " + std::to_string(r.generation) + ", individual " +
         std::to_string(r.individual);
}

// "pss = ?9, prn = ?10, ...".
std::string GeneAssignments(int first) {
  std::string out;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    out += std::string(i ? ", " : "") + sim::kGenes[i].name + " = ?" + std::to_string(first + i);
  }
  return out;
}

// The genes of a serialized genome, for the gene columns.
bool GenesOf(const std::string& genome, double (&genes)[sim::kGenomeSize]) {
  pb::Genome g;
  if (!g.ParseFromString(genome)) return false;
  proto::GenomeToGenes(g, genes);
  return true;
}

// Binds ?1..?15 of an insert or update of the evaluations (or validations) table.
bool BindEvaluation(Statement& s, const std::string& run_id, const EvaluationRecord& r,
                    const std::string& table, std::string* error) {
  double genes[sim::kGenomeSize];
  if (!GenesOf(r.genome, genes)) {
    *error = "the genome of " + EvaluationName(r) + " does not parse";
    return false;
  }
  for (int i = 0; i < sim::kGenomeSize; ++i) s.Bind(9 + i, genes[i]);
  s.Bind(1, static_cast<int64_t>(r.generation));
  s.Bind(2, static_cast<int64_t>(r.individual));
  s.BindBlob(3, r.genome);
  s.Bind(4, r.fitness);
  s.BindBlob(5, r.trials);
  s.BindText(6, r.worker);
  s.Bind(7, r.seconds);
  s.BindText(8, EvaluationDigest(run_id, r, table));
  return true;
}

}  // namespace

bool RunStore::SaveEvaluation(const EvaluationRecord& r, bool* duplicate, std::string* error) {
  return InsertRow("evaluations", r, duplicate, error);
}

bool RunStore::SaveValidation(const EvaluationRecord& r, bool* duplicate, std::string* error) {
  if (!has_validations_) {
    *error = path_ + ": this store (made before the validation step) has no validations table";
    return false;
  }
  return InsertRow("validations", r, duplicate, error);
}

bool RunStore::InsertRow(const std::string& table, const EvaluationRecord& r, bool* duplicate,
                         std::string* error) {
  Statement s(db_, ("INSERT OR IGNORE INTO " + table +
                    " (generation, individual, genome, fitness, trials, worker, seconds, digest, " +
                    GeneColumnList() +
                    ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)")
                       .c_str());
  if (!BindEvaluation(s, info_.run_id, r, table, error)) return false;
  if (s.Step() != SQLITE_DONE) {
    *error = path_ + ": cannot store a row of " + table + ": " + s.Error();
    return false;
  }
  *duplicate = sqlite3_changes(db_) == 0;
  return true;
}

bool RunStore::ReplaceEvaluation(const EvaluationRecord& r, std::string* error) {
  return ReplaceRow("evaluations", r, error);
}

bool RunStore::ReplaceValidation(const EvaluationRecord& r, std::string* error) {
  return ReplaceRow("validations", r, error);
}

bool RunStore::ReplaceRow(const std::string& table, const EvaluationRecord& r, std::string* error) {
  Statement s(db_, ("UPDATE " + table +
                    " SET genome = ?3, fitness = ?4, trials = ?5, worker = ?6, "
                    "seconds = ?7, digest = ?8, " +
                    GeneAssignments(9) + " WHERE generation = ?1 AND individual = ?2")
                       .c_str());
  if (!BindEvaluation(s, info_.run_id, r, table, error)) return false;
  if (s.Step() != SQLITE_DONE) {
    *error = path_ + ": cannot replace a row of " + table + ": " + s.Error();
    return false;
  }
  if (sqlite3_changes(db_) != 1) {
    *error = path_ + ": no stored row of " + table + " for generation " +
             std::to_string(r.generation) + ", individual " + std::to_string(r.individual) +
             " to replace";
    return false;
  }
  return true;
}

std::string RunStore::SelectEvaluations(const std::string& table) const {
  std::string nulls;
  for (int i = 0; i < sim::kGenomeSize; ++i) nulls += i ? ", NULL" : "NULL";
  return std::string("SELECT generation, individual, genome, fitness, trials, worker, seconds, ") +
         (has_digests_ ? "digest, " + GeneColumnList() : "NULL, " + nulls) + " FROM " + table + " ";
}

std::string RunStore::SelectGenerations() const {
  return std::string(
             "SELECT generation, best, mean, worst, sd, diversity, best_individual, "
             "best_genome, best_so_far, best_so_far_generation, best_so_far_genome, "
             "stop_reason, checkpoint, ") +
         (has_digests_ ? "digest" : "NULL") + " FROM generations ";
}

namespace {
EvaluationRecord ReadEvaluation(Statement& s, std::string* digest) {
  EvaluationRecord r;
  r.generation = static_cast<int>(s.Int(0));
  r.individual = static_cast<int>(s.Int(1));
  r.genome = s.Bytes(2);
  r.fitness = s.Real(3);
  r.trials = s.Bytes(4);
  r.worker = s.Bytes(5);
  r.seconds = s.Real(6);
  *digest = s.Bytes(7);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    r.gene_columns[static_cast<size_t>(i)] = s.IsNull(8 + i) ? std::nan("") : s.Real(8 + i);
  }
  return r;
}

GenerationRecord ReadGeneration(Statement& s, std::string* digest) {
  GenerationRecord r;
  r.generation = static_cast<int>(s.Int(0));
  r.best = s.Real(1);
  r.mean = s.Real(2);
  r.worst = s.Real(3);
  r.sd = s.Real(4);
  r.diversity = s.Real(5);
  r.best_individual = static_cast<int>(s.Int(6));
  r.best_genome = s.Bytes(7);
  r.best_so_far = s.Real(8);
  r.best_so_far_generation = static_cast<int>(s.Int(9));
  r.best_so_far_genome = s.Bytes(10);
  r.stop_reason = s.Bytes(11);
  r.checkpoint = s.Bytes(12);
  *digest = s.Bytes(13);
  return r;
}
}  // namespace

bool RunStore::EvaluationIntact(const EvaluationRecord& r, const std::string& digest,
                                const std::string& table) const {
  return !has_digests_ || digest == EvaluationDigest(info_.run_id, r, table);
}

bool RunStore::GenerationIntact(const GenerationRecord& r, const std::string& digest) const {
  return !has_digests_ || digest == GenerationDigest(info_.run_id, r);
}

std::string RunStore::Damaged(const std::string& row) const {
  return path_ + ": " + row +
         " does not match its digest: the store was changed or damaged after it was written "
         "(forage-master verify lists every such row)";
}

bool RunStore::QueryEvaluations(const std::string& clauses, const std::vector<int64_t>& params,
                                std::vector<EvaluationRecord>* out,
                                std::vector<std::string>* damaged, std::string* error,
                                const std::string& table) {
  Statement s(db_, (SelectEvaluations(table) + clauses).c_str());
  for (size_t i = 0; i < params.size(); ++i) s.Bind(static_cast<int>(i) + 1, params[i]);
  out->clear();
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    std::string digest;
    EvaluationRecord r = ReadEvaluation(s, &digest);
    if (!EvaluationIntact(r, digest, table)) {
      const std::string name =
          (table == "evaluations" ? "" : "the validation row of ") + EvaluationName(r);
      if (!damaged) {
        *error = Damaged(name);
        return false;
      }
      damaged->push_back(name);
    }
    out->push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) {
    *error = path_ + ": " + s.Error();
    return false;
  }
  return true;
}

bool RunStore::QueryGenerations(const std::string& clauses, std::vector<GenerationRecord>* out,
                                std::vector<std::string>* damaged, std::string* error) {
  Statement s(db_, (SelectGenerations() + clauses).c_str());
  out->clear();
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    std::string digest;
    GenerationRecord r = ReadGeneration(s, &digest);
    if (!GenerationIntact(r, digest)) {
      const std::string name = "generation " + std::to_string(r.generation) + "'s row";
      if (!damaged) {
        *error = Damaged(name);
        return false;
      }
      damaged->push_back(name);
    }
    out->push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) {
    *error = path_ + ": " + s.Error();
    return false;
  }
  return true;
}

bool RunStore::LoadEvaluation(int generation, int individual, std::optional<EvaluationRecord>* out,
                              std::string* error) {
  std::vector<EvaluationRecord> rows;
  out->reset();
  if (!QueryEvaluations("WHERE generation = ?1 AND individual = ?2", {generation, individual},
                        &rows, nullptr, error)) {
    return false;
  }
  if (!rows.empty()) *out = std::move(rows.front());
  return true;
}

bool RunStore::LoadEvaluations(int generation, std::vector<EvaluationRecord>* out,
                               std::string* error) {
  return QueryEvaluations("WHERE generation = ?1 ORDER BY individual", {generation}, out, nullptr,
                          error);
}

bool RunStore::LoadValidations(std::vector<EvaluationRecord>* out, std::string* error) {
  out->clear();
  if (!has_validations_) return true;  // an older store, read as it is: none yet
  return QueryEvaluations("ORDER BY generation, individual", {}, out, nullptr, error,
                          "validations");
}

bool RunStore::RankedEvaluations(int distinct, std::vector<RankedEvaluation>* out,
                                 std::string* error) {
  out->clear();
  // Highest fitness first; ties in the order the GA made them. Only the
  // columns the ranking needs (the store was verified when it was opened to
  // write, and `verify` checks every digest).
  Statement s(db_,
              "SELECT generation, individual, fitness, genome FROM evaluations ORDER BY fitness "
              "DESC, generation, individual");
  std::set<std::string> seen;
  int rc;
  while (static_cast<int>(out->size()) < distinct && (rc = s.Step()) == SQLITE_ROW) {
    RankedEvaluation r;
    r.generation = static_cast<int>(s.Int(0));
    r.individual = static_cast<int>(s.Int(1));
    r.fitness = s.Real(2);
    r.genome = s.Bytes(3);
    if (seen.insert(r.genome).second) out->push_back(std::move(r));
  }
  if (static_cast<int>(out->size()) < distinct && rc != SQLITE_DONE) {
    *error = path_ + ": cannot rank the evaluations for validation: " + s.Error();
    return false;
  }
  return true;
}

bool RunStore::RecordOtherBuild(const std::string& build_id, std::string* error) {
  if (build_id == info_.build_id || std::find(info_.other_builds.begin(), info_.other_builds.end(),
                                              build_id) != info_.other_builds.end()) {
    return true;
  }
  std::string value;
  for (const std::string& b : info_.other_builds) value += b + "\n";
  value += build_id;
  Statement row(db_, "INSERT OR REPLACE INTO run (key, value) VALUES ('other_builds', ?1)");
  row.BindBlob(1, value);
  if (row.Step() != SQLITE_DONE) {
    *error = path_ + ": cannot record build " + build_id + ": " + row.Error();
    return false;
  }
  info_.other_builds.push_back(build_id);
  return true;
}

int64_t RunStore::CountEvaluations() {
  Statement s(db_, "SELECT COUNT(*) FROM evaluations");
  return s.Step() == SQLITE_ROW ? s.Int(0) : -1;
}

bool RunStore::SaveGeneration(const GenerationRecord& record, const std::string& checkpoint,
                              std::string* error) {
  GenerationRecord r = record;
  r.checkpoint = checkpoint;
  // The checkpoint is the run's recovery point: sync it fully to disk.
  if (!Exec("PRAGMA synchronous = FULL; BEGIN IMMEDIATE", error)) return false;
  Statement s(db_,
              "INSERT INTO generations (generation, best, mean, worst, sd, diversity, "
              "best_individual, best_genome, best_so_far, best_so_far_generation, "
              "best_so_far_genome, stop_reason, checkpoint, digest) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
  s.Bind(1, static_cast<int64_t>(r.generation));
  s.Bind(2, r.best);
  s.Bind(3, r.mean);
  s.Bind(4, r.worst);
  s.Bind(5, r.sd);
  s.Bind(6, r.diversity);
  s.Bind(7, static_cast<int64_t>(r.best_individual));
  s.BindBlob(8, r.best_genome);
  s.Bind(9, r.best_so_far);
  s.Bind(10, static_cast<int64_t>(r.best_so_far_generation));
  s.BindBlob(11, r.best_so_far_genome);
  s.BindText(12, r.stop_reason);
  s.BindBlob(13, r.checkpoint);
  s.BindText(14, GenerationDigest(info_.run_id, r));
  if (s.Step() != SQLITE_DONE) {
    *error = path_ + ": cannot store generation " + std::to_string(r.generation) + ": " + s.Error();
    std::string ignored;
    static_cast<void>(
        Exec("ROLLBACK; PRAGMA synchronous = NORMAL", &ignored));  // the first error is reported
    return false;
  }
  if (!Exec("COMMIT; PRAGMA synchronous = NORMAL", error)) return false;
  CheckpointWal(/*wait_for_readers=*/false);
  return true;
}

bool RunStore::LastCheckpoint(int* generation, std::string* checkpoint, bool* found,
                              std::string* error) {
  std::vector<GenerationRecord> last;
  if (!QueryGenerations("ORDER BY generation DESC LIMIT 1", &last, nullptr, error)) return false;
  *found = !last.empty();
  if (*found) {
    *generation = last.front().generation;
    *checkpoint = std::move(last.front().checkpoint);
  }
  return true;
}

bool RunStore::History(std::vector<GenerationRecord>* out, std::string* error) {
  return QueryGenerations("ORDER BY generation", out, nullptr, error);
}

RunStore::Snapshot::Snapshot(RunStore& store) : store_(store) {
  // A deferred BEGIN: the first read fixes the snapshot.
  std::string ignored;  // a failed BEGIN leaves the reads as they were, one by one
  began_ = sqlite3_get_autocommit(store_.db_) != 0 && store_.Exec("BEGIN", &ignored);
}

RunStore::Snapshot::~Snapshot() {
  std::string ignored;  // only reads ran: nothing to lose
  if (began_) static_cast<void>(store_.Exec("COMMIT", &ignored));
}

bool RunStore::Scan(StoreScan* out, std::string* error) {
  const Snapshot snapshot(*this);
  *out = StoreScan{};
  out->has_digests = has_digests_;
  return QueryEvaluations("ORDER BY generation, individual", {}, &out->evaluations, &out->damaged,
                          error) &&
         QueryGenerations("ORDER BY generation", &out->generations, &out->damaged, error) &&
         (!has_validations_ ||
          QueryEvaluations("ORDER BY generation, individual", {}, &out->validations, &out->damaged,
                           error, "validations"));
}

bool RunStore::AddDigests(std::string* error) {
  // Upgrades a version 1 store: the rows as they are now get their digests
  // and gene columns, and the views are made.
  std::string alter =
      "BEGIN IMMEDIATE; ALTER TABLE evaluations ADD COLUMN digest TEXT; ALTER TABLE "
      "generations ADD COLUMN digest TEXT;";
  for (const sim::GeneInfo& g : sim::kGenes) {
    alter += std::string(" ALTER TABLE evaluations ADD COLUMN ") + g.name + " REAL;";
  }
  alter += ViewsDdl();
  if (!Exec(alter.c_str(), error)) {
    std::string ignored;
    static_cast<void>(Exec("ROLLBACK", &ignored));  // the first error is reported
    return false;
  }
  StoreScan scan;
  bool ok = Scan(&scan, error);
  for (size_t i = 0; ok && i < scan.evaluations.size(); ++i) {
    const EvaluationRecord& r = scan.evaluations[i];
    Statement u(db_, ("UPDATE evaluations SET digest = ?3, " + GeneAssignments(4) +
                      " WHERE generation = ?1 AND individual = ?2")
                         .c_str());
    u.Bind(1, static_cast<int64_t>(r.generation));
    u.Bind(2, static_cast<int64_t>(r.individual));
    u.BindText(3, EvaluationDigest(info_.run_id, r));
    double genes[sim::kGenomeSize] = {};
    if (!GenesOf(r.genome, genes)) {
      *error = path_ + ": cannot upgrade: the genome of " + EvaluationName(r) + " does not parse";
      ok = false;
      break;
    }
    for (int g = 0; g < sim::kGenomeSize; ++g) u.Bind(4 + g, genes[g]);
    if (u.Step() != SQLITE_DONE) {
      *error = path_ + ": cannot upgrade: " + u.Error();
      ok = false;
    }
  }
  for (size_t i = 0; ok && i < scan.generations.size(); ++i) {
    const GenerationRecord& r = scan.generations[i];
    Statement u(db_, "UPDATE generations SET digest = ?2 WHERE generation = ?1");
    u.Bind(1, static_cast<int64_t>(r.generation));
    u.BindText(2, GenerationDigest(info_.run_id, r));
    if (u.Step() != SQLITE_DONE) {
      *error = path_ + ": cannot upgrade: " + u.Error();
      ok = false;
    }
  }
  const std::string version = "PRAGMA user_version = " + std::to_string(kDigestsVersion) + ";";
  if (!ok || !Exec(version.c_str(), error) || !Exec("COMMIT", error)) {
    std::string ignored;
    static_cast<void>(Exec("ROLLBACK", &ignored));  // the first error is reported
    return false;
  }
  has_digests_ = true;
  return true;
}

}  // namespace forage::master
