// The run store: RUN_DIR/run.db, one SQLite database per run, in WAL mode.
//
// It holds the run's identity (config text, seed, build id), every evaluation
// the moment it arrives, and after each complete generation that generation's
// statistics together with the GA checkpoint, written in one transaction. A
// killed master therefore loses nothing that was committed: `resume` reads the
// last checkpoint and the evaluations of the generation in progress.
//
// Every row carries a BLAKE2b digest of its columns (and the run id), checked
// whenever the row is read: a row changed or damaged after it was written (a
// flipped bit that SQLite's own checks pass) is an error naming the row,
// never a silent change. Scan() reads every row for `forage-master verify`.
//
// Not thread-safe: one RunStore per thread (the master uses it from its event
// loop only). Blobs are opaque bytes (serialized protobuf messages) to this
// class.
#ifndef FORAGE_MASTER_STORE_RUN_STORE_H_
#define FORAGE_MASTER_STORE_RUN_STORE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"

struct sqlite3;

namespace forage::master {

struct RunInfo {
  std::string run_id;       // deterministic: a digest of config, seed and build id
  std::string config_name;  // the config file it came from (for display)
  std::string config_text;  // the textproto, exactly as given
  uint64_t seed = 0;
  std::string build_id;
  std::string created_utc;  // ISO 8601, for display only
  // What the run's fitness counts, resolved when the run was made (the
  // config's model.fitness_count, else its profile's). A store made before
  // the count existed has none, and its fitness counted deliveries.
  sim::FitnessCount fitness_count = sim::FitnessCount::kDeliveries;
  // Builds other than build_id that continued the run (resume
  // --allow-other-build), in the order they first did: their generations
  // need not match an undisturbed run's.
  std::vector<std::string> other_builds;
};

// A run's id: a digest of its config text, seed and build id (the build that
// made the run), 16 hex digits. Every row's digest is keyed by it, so a
// change of any of the three shows as a run whose id does not match.
std::string RunIdOf(const std::string& config_text, uint64_t seed, const std::string& build_id);

struct EvaluationRecord {
  int generation = 0;
  int individual = 0;
  std::string genome;  // serialized forage.pb.Genome
  double fitness = 0.0;
  std::string trials;    // serialized forage.pb.TrialMetricsList
  std::string worker;    // who computed it (display only)
  double seconds = 0.0;  // wall time on the worker (display only)
  // The genes as stored in their own columns (for SQL readers), in gene
  // order, as read back; NaN in a version 1 store. Written from `genome`.
  std::array<double, 7> gene_columns{};
};

struct GenerationRecord {
  int generation = 0;
  double best = 0.0, mean = 0.0, worst = 0.0, sd = 0.0, diversity = 0.0;
  int best_individual = 0;
  std::string best_genome;   // serialized forage.pb.Genome of this generation's best
  double best_so_far = 0.0;  // best fitness over generations 0..generation
  int best_so_far_generation = 0;
  std::string best_so_far_genome;  // serialized forage.pb.Genome
  std::string stop_reason;         // "" while running, else why the run stopped here
  std::string checkpoint;          // serialized forage.pb.Checkpoint taken after it
};

// An evaluation as RankedEvaluations() lists it.
struct RankedEvaluation {
  int generation = 0;
  int individual = 0;
  double fitness = 0.0;
  std::string genome;  // serialized forage.pb.Genome
};

// Every row of a store, as Scan() reads it.
struct StoreScan {
  std::vector<EvaluationRecord> evaluations;  // by generation, individual
  std::vector<GenerationRecord> generations;  // by generation
  std::vector<EvaluationRecord> validations;  // by the candidate's generation, individual
  std::vector<std::string> damaged;           // rows that do not match their digest
  bool has_digests = true;                    // false: a version 1 store, read as it is
};

class RunStore {
 public:
  // Creates DIR (if needed) and DIR/run.db. Fails, touching nothing, when
  // run.db already exists; on any later failure it removes the run.db it made.
  static std::unique_ptr<RunStore> Create(const std::string& dir, const RunInfo& info,
                                          std::string* error);
  // Closes and deletes a store made by Create that holds no evaluation yet
  // (the run never started: its endpoint did not bind, say), so that the same
  // `evolve` can be tried again. Refuses, keeping the store, otherwise.
  [[nodiscard]] static bool DiscardUnstarted(std::unique_ptr<RunStore> store, std::string* error);
  // Opens DIR/run.db. Fails with a message saying which when it is missing,
  // not an SQLite file (or corrupt), or not a forage run store.
  static std::unique_ptr<RunStore> Open(const std::string& dir, std::string* error);
  // Opens DIR/run.db for reading only (status, export, verify): it works in a
  // directory this process cannot write, and never changes the store. Every
  // write fails.
  static std::unique_ptr<RunStore> OpenReadOnly(const std::string& dir, std::string* error);
  ~RunStore();
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;

  const RunInfo& info() const { return info_; }
  // False for a store made before the validation step (schema version 1 or
  // 2): its run has none, and SaveValidation fails.
  bool has_validations() const { return has_validations_; }
  const std::string& path() const { return path_; }

  // Records that `build_id`, if it is not the run's own or already listed,
  // continues the run (RunInfo::other_builds).
  [[nodiscard]] bool RecordOtherBuild(const std::string& build_id, std::string* error);

  // Commits one evaluation. An evaluation already stored for the same
  // (generation, individual) is left as it is, and *duplicate is set.
  [[nodiscard]] bool SaveEvaluation(const EvaluationRecord& record, bool* duplicate,
                                    std::string* error);
  // Overwrites the stored evaluation of (generation, individual) (one that
  // was outvoted); false when there is none.
  [[nodiscard]] bool ReplaceEvaluation(const EvaluationRecord& record, std::string* error);
  [[nodiscard]] bool LoadEvaluation(int generation, int individual,
                                    std::optional<EvaluationRecord>* out, std::string* error);
  [[nodiscard]] bool LoadEvaluations(int generation, std::vector<EvaluationRecord>* out,
                                     std::string* error);
  int64_t CountEvaluations();

  // The validation of the run's best genomes (validation.h): rows with the
  // columns of an evaluation, keyed by the evaluation each candidate was
  // chosen from. SaveValidation leaves a stored row as it is (*duplicate).
  [[nodiscard]] bool SaveValidation(const EvaluationRecord& record, bool* duplicate,
                                    std::string* error);
  [[nodiscard]] bool ReplaceValidation(const EvaluationRecord& record, std::string* error);
  // Every validation row (none in a store older than the table).
  [[nodiscard]] bool LoadValidations(std::vector<EvaluationRecord>* out, std::string* error);
  // The first `distinct` evaluations with distinct genomes, by fitness
  // (highest first; ties in generation, individual order). Reads no trials
  // and checks no digest: for choosing, not for trusting.
  [[nodiscard]] bool RankedEvaluations(int distinct, std::vector<RankedEvaluation>* out,
                                       std::string* error);

  // Commits a generation's statistics and the checkpoint taken after it, in
  // one transaction, with a full sync.
  [[nodiscard]] bool SaveGeneration(const GenerationRecord& record, const std::string& checkpoint,
                                    std::string* error);
  // The last checkpoint, or false in *found when there is none yet. Reads
  // (these and the loads above) fail on a row that does not match its digest.
  [[nodiscard]] bool LastCheckpoint(int* generation, std::string* checkpoint, bool* found,
                                    std::string* error);
  [[nodiscard]] bool History(std::vector<GenerationRecord>* out, std::string* error);
  // Every row, damaged ones included (listed in out->damaged); for `verify`.
  // All of them as of one moment, even while a master commits.
  [[nodiscard]] bool Scan(StoreScan* out, std::string* error);

  // Holds one read transaction for its lifetime, so that every read through
  // the store sees it as of one moment, as a master keeps committing (reads
  // of several tables would otherwise disagree: a generation's checkpoint
  // without all its evaluations). Inside a transaction already open it does
  // nothing. The store must outlive it.
  class Snapshot {
   public:
    explicit Snapshot(RunStore& store);
    ~Snapshot();
    Snapshot(const Snapshot&) = delete;
    Snapshot& operator=(const Snapshot&) = delete;

   private:
    RunStore& store_;
    bool began_ = false;
  };

 private:
  RunStore(sqlite3* db, std::string path);
  // Create's work; *made_file says whether it got as far as making run.db.
  static std::unique_ptr<RunStore> OpenAs(const std::string& dir, bool read_only,
                                          std::string* error, int* sqlite_code = nullptr);
  static std::unique_ptr<RunStore> CreateNew(const std::string& dir, const RunInfo& info,
                                             bool* made_file, std::string* error);
  [[nodiscard]] bool Exec(const char* sql, std::string* error);
  [[nodiscard]] bool AddDigests(std::string* error);
  // Writes of the evaluations or validations table, which share their columns.
  [[nodiscard]] bool InsertRow(const std::string& table, const EvaluationRecord& record,
                               bool* duplicate, std::string* error);
  [[nodiscard]] bool ReplaceRow(const std::string& table, const EvaluationRecord& record,
                                std::string* error);
  std::string SelectEvaluations(const std::string& table) const;
  std::string SelectGenerations() const;
  // The rows the SELECT with `clauses` (WHERE / ORDER BY, ?1... bound to
  // `params`) yields. A row that does not match its digest is an error, or,
  // with `damaged`, listed there and kept.
  bool QueryEvaluations(const std::string& clauses, const std::vector<int64_t>& params,
                        std::vector<EvaluationRecord>* out, std::vector<std::string>* damaged,
                        std::string* error, const std::string& table = "evaluations");
  bool QueryGenerations(const std::string& clauses, std::vector<GenerationRecord>* out,
                        std::vector<std::string>* damaged, std::string* error);
  [[nodiscard]] bool EvaluationIntact(const EvaluationRecord& r, const std::string& digest,
                                      const std::string& table) const;
  [[nodiscard]] bool GenerationIntact(const GenerationRecord& r, const std::string& digest) const;
  std::string Damaged(const std::string& row) const;
  // wait_for_readers: wait (up to the busy timeout) for readers to let the
  // whole WAL move into run.db, rather than move what they allow now.
  void CheckpointWal(bool wait_for_readers = true);
  [[nodiscard]] bool LoadInfo(std::string* error);

  sqlite3* db_;
  std::string path_;
  bool read_only_ = false;
  bool has_digests_ = true;
  bool has_validations_ = true;
  RunInfo info_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_STORE_RUN_STORE_H_
