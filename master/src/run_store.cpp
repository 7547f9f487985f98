#include "forage/master/run_store.h"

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
#include "run_store_tables.h"

namespace forage::master {

namespace {

// 'FRGE': marks an SQLite file as a forage run store (PRAGMA application_id).
constexpr int kApplicationId = 0x46524745;
// 2: a digest column in both tables; 3: the validations table. A version 1
// store is upgraded to version 2 when a master opens it to write, and read as
// it is otherwise. A version 2 store stays one: its run was made without a
// validation step and keeps none (validation.h).
constexpr int kSchemaVersion = 3;
constexpr int kDigestsVersion = 2;
// How long a statement waits for a lock another process holds.
constexpr int kBusyTimeoutMs = 5000;

// A primary result code that says another process was changing the store
// (the master, its WAL index), not that the store is damaged: worth a retry.
bool BusyWithAnother(int code) {
  return code == SQLITE_BUSY || code == SQLITE_LOCKED || code == SQLITE_READONLY ||
         code == SQLITE_PROTOCOL;
}
static_assert(sim::kGenomeSize == 7, "EvaluationRecord::gene_columns has seven genes");

const char kSchema[] = R"sql(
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
const char kValidationsSchema[] = R"sql(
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

std::string WithGenes(std::string ddl) {
  const std::string mark = "@GENES@";
  ddl.replace(ddl.find(mark), mark.size(), GeneColumnsDdl());
  return ddl;
}

// The whole schema: the tables above with the evaluations' gene columns,
// and the views for SQL readers.
std::string SchemaDdl() { return WithGenes(kSchema) + WithGenes(kValidationsSchema) + ViewsDdl(); }

// An owned prepared statement.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool ok() const { return stmt_ != nullptr; }
  void Bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void Bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  void BindText(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void BindBlob(int i, const std::string& v) {
    sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  int Step() { return sqlite3_step(stmt_); }
  int64_t Int(int col) { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Bytes(int col) {
    const void* p = sqlite3_column_blob(stmt_, col);
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::string(static_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
  }
  std::string Error() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string DbPath(const std::string& dir) {
  return (std::filesystem::path(dir) / "run.db").string();
}

bool PragmaInt(sqlite3* db, const char* pragma, int* out) {
  Statement s(db, pragma);
  if (!s.ok() || s.Step() != SQLITE_ROW) return false;
  *out = static_cast<int>(s.Int(0));
  return true;
}

// Removes run.db and SQLite's WAL and shared-memory files beside it.
void RemoveStoreFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

}  // namespace

namespace {

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

std::string RunIdOf(const std::string& config_text, uint64_t seed, const std::string& build_id) {
  char buf[24];
  std::snprintf(
      buf, sizeof buf, "%016llx",
      static_cast<unsigned long long>(sim::MixSeed(Fnv1a(config_text), seed, Fnv1a(build_id))));
  return buf;
}

RunStore::RunStore(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
RunStore::~RunStore() {
  if (!read_only_) CheckpointWal();
  sqlite3_close(db_);
}

void RunStore::CheckpointWal(bool wait_for_readers) {
  // Moves every committed page into run.db and empties run.db-wal, so that
  // run.db alone holds every completed generation. A reader in the middle of
  // a read (status, verify, a dashboard) makes this a partial checkpoint: the
  // next one catches up, and the data is safe in the WAL meanwhile. Only the
  // last checkpoint waits for readers: waiting after every generation (up to
  // the busy timeout each) made a 6-s run take 135 s under three readers.
  if (!wait_for_readers) sqlite3_busy_timeout(db_, 0);
  sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  if (!wait_for_readers) sqlite3_busy_timeout(db_, kBusyTimeoutMs);
}

bool RunStore::Exec(const char* sql, std::string* error) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    *error = path_ + ": " + (message ? message : sqlite3_errmsg(db_));
    sqlite3_free(message);
    return false;
  }
  return true;
}

std::unique_ptr<RunStore> RunStore::Create(const std::string& dir, const RunInfo& info,
                                           std::string* error) {
  bool made_file = false;
  std::unique_ptr<RunStore> store = CreateNew(dir, info, &made_file, error);
  if (!store && made_file) {
    // A half-made store would make the next `evolve` refuse and `resume` fail.
    RemoveStoreFiles(DbPath(dir));
  }
  return store;
}

bool RunStore::DiscardUnstarted(std::unique_ptr<RunStore> store, std::string* error) {
  if (store->CountEvaluations() != 0) {
    *error = store->path() + " holds evaluations: kept";
    return false;
  }
  const std::string path = store->path();
  store.reset();  // closes the database (and checkpoints the WAL) first
  RemoveStoreFiles(path);
  return true;
}

namespace {

// Makes `path` the name of the finished file `tmp`, atomically and only if
// nothing has that name yet: of two masters racing for one new directory,
// one publishes its store and the other is told it exists. False with errno
// (EEXIST when the name is taken).
bool PublishNew(const std::string& tmp, const std::string& path) {
  if (renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) return false;
  // A file system without renameat2's flag: a hard link is just as exclusive.
  if (link(tmp.c_str(), path.c_str()) != 0) return false;
  unlink(tmp.c_str());
  return true;
}

// Removes the drafts of stores (run.db.new-PID) that masters killed while
// making them left in `dir`: those whose process is gone.
void RemoveAbandonedDrafts(const std::string& dir) {
  std::error_code ec;
  const std::string prefix = "run.db.new-";
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const pid_t pid = static_cast<pid_t>(std::atoll(name.c_str() + prefix.size()));
    if (pid > 0 && kill(pid, 0) != 0 && errno == ESRCH) std::filesystem::remove(entry.path(), ec);
  }
}

std::string AlreadyExists(const std::string& path, const std::string& dir) {
  return path + " already exists: this directory holds a run (use `resume " + dir +
         "`, or choose another --run-dir)";
}

}  // namespace

std::unique_ptr<RunStore> RunStore::CreateNew(const std::string& dir, const RunInfo& info,
                                              bool* made_file, std::string* error) {
  const std::string path = DbPath(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    *error = "cannot create run directory " + dir + ": " + ec.message();
    return nullptr;
  }
  if (std::filesystem::exists(path, ec)) {
    *error = AlreadyExists(path, dir);
    return nullptr;
  }
  // The store is made whole under a name of this process's, and only then
  // given its own: a master killed while making it (or a failure) leaves no
  // half-made run.db that the next `evolve` would refuse and `resume` could
  // not read, only this file, which the next attempt of this pid replaces.
  const std::string tmp = path + ".new-" + std::to_string(getpid());
  RemoveStoreFiles(tmp);
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(tmp.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    *error = "cannot create " + tmp + ": " + sqlite3_errmsg(db);
    sqlite3_close(db);
    RemoveStoreFiles(tmp);
    return nullptr;
  }
  {
    std::unique_ptr<RunStore> draft(new RunStore(db, tmp));
    draft->read_only_ = true;  // closing it must not checkpoint into a store being removed
    const std::string pragmas = "PRAGMA application_id = " + std::to_string(kApplicationId) +
                                "; PRAGMA user_version = " + std::to_string(kSchemaVersion) +
                                "; PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL;";
    bool ok = draft->Exec(pragmas.c_str(), error) && draft->Exec("BEGIN", error) &&
              draft->Exec(SchemaDdl().c_str(), error);
    const std::pair<const char*, std::string> rows[] = {
        {"run_id", info.run_id},
        {"config_name", info.config_name},
        {"config_text", info.config_text},
        {"seed", std::to_string(info.seed)},
        {"build_id", info.build_id},
        {"created_utc", info.created_utc},
        {"fitness_count", pb::FitnessCount_Name(proto::FromFitnessCount(info.fitness_count))}};
    for (const auto& [key, value] : rows) {
      if (!ok) break;
      Statement row(db, "INSERT INTO run (key, value) VALUES (?1, ?2)");
      row.BindText(1, key);
      row.BindBlob(2, value);
      if (row.Step() != SQLITE_DONE) {
        *error = tmp + ": " + row.Error();
        ok = false;
      }
    }
    // Closing the only connection moves the WAL into the file and removes it.
    ok = ok && draft->Exec("COMMIT", error);
    if (ok) draft->CheckpointWal();
    if (!ok) {
      draft.reset();
      RemoveStoreFiles(tmp);
      return nullptr;
    }
  }
  if (!PublishNew(tmp, path)) {
    *error = errno == EEXIST ? AlreadyExists(path, dir)
                             : "cannot create " + path + ": " + std::strerror(errno);
    RemoveStoreFiles(tmp);
    return nullptr;
  }
  *made_file = true;
  RemoveStoreFiles(tmp);  // what the closed draft may have left beside its file
  RemoveAbandonedDrafts(dir);
  return OpenAs(dir, /*read_only=*/false, error);
}

std::unique_ptr<RunStore> RunStore::Open(const std::string& dir, std::string* error) {
  return OpenAs(dir, /*read_only=*/false, error);
}

std::unique_ptr<RunStore> RunStore::OpenReadOnly(const std::string& dir, std::string* error) {
  // A reader that may not write the directory reads a live store through
  // the master's WAL index, read-only. While the master is changing that
  // index SQLite answers READONLY (it cannot rebuild the index itself) or
  // BUSY for a moment, or a check comes back without a row: try again, for
  // up to 5 s, before calling the store unreadable.
  for (int attempt = 0;; ++attempt) {
    int code = SQLITE_OK;
    std::unique_ptr<RunStore> store = OpenAs(dir, /*read_only=*/true, error, &code);
    if (store || !BusyWithAnother(code) || attempt == 100) return store;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

namespace {
// An SQLite URI for `path`: every byte but unreserved ones percent-encoded.
std::string FileUri(const std::string& path, const char* query) {
  std::string uri = "file:";
  static const char* hex = "0123456789ABCDEF";
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '.' || c == '_' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += hex[c >> 4];
      uri += hex[c & 15];
    }
  }
  return uri + query;
}
}  // namespace

std::unique_ptr<RunStore> RunStore::OpenAs(const std::string& dir, bool read_only,
                                           std::string* error, int* sqlite_code) {
  const std::string path = DbPath(dir);
  if (!std::filesystem::exists(path)) {
    *error = path + " does not exist: " + dir + " is not a run directory (start one with `evolve`)";
    return nullptr;
  }
  sqlite3* db = nullptr;
  int rc;
  if (read_only) {
    // In a directory this process may not write (a read-only mount, another
    // user's run) SQLite cannot make the WAL's index. While a master has the
    // store open its WAL file exists, and SQLite reads through the master's
    // index read-only; only a store without one (no master since it closed)
    // is read as immutable. An immutable read of a live store would see
    // run.db mid-checkpoint and call it corrupt.
    const bool writable = access(dir.c_str(), W_OK) == 0 && access(path.c_str(), W_OK) == 0;
    const bool live = std::filesystem::exists(path + "-wal");
    const std::string uri = FileUri(path, writable || live ? "?mode=ro" : "?immutable=1");
    rc = sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  } else {
    rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
  }
  if (rc != SQLITE_OK) {
    *error = "cannot open " + path + ": " + sqlite3_errmsg(db);
    sqlite3_close(db);
    return nullptr;
  }
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  std::unique_ptr<RunStore> store(new RunStore(db, path));
  store->read_only_ = read_only;
  // What a failed step answered (the primary result code), for the caller
  // to tell a busy or changing store from a damaged one.
  const auto note_code = [&] {
    const int code = sqlite3_errcode(db) & 0xff;
    if (sqlite_code) *sqlite_code = code;
    return code;
  };
  // A reader holds one read transaction for as long as it has the store
  // open: every read of a command sees the same moment of a live run, and
  // only its first read can meet the master changing the WAL index (which a
  // reader without write access to the directory is told as READONLY or
  // BUSY); once the transaction holds, the master works around it.
  if (read_only && !store->Exec("BEGIN", error)) {
    note_code();
    return nullptr;
  }
  int app_id = 0, version = 0;
  if (!PragmaInt(db, "PRAGMA application_id", &app_id)) {
    const int code = note_code();
    if (code == SQLITE_IOERR || code == SQLITE_FULL || code == SQLITE_CANTOPEN ||
        BusyWithAnother(code)) {
      // The disk or another process, not the file: nothing says it is damaged.
      *error = "cannot read " + path + ": " + sqlite3_errmsg(db) +
               " (the disk full, failing or unreachable, or a master busy with it: the store "
               "itself may be fine)";
    } else {
      *error = path + " is not a forage run store: " + sqlite3_errmsg(db) +
               " (the file is corrupt or not an SQLite database)";
    }
    return nullptr;
  }
  if (app_id != kApplicationId) {
    *error = path + " is an SQLite database but not a forage run store (application_id " +
             std::to_string(app_id) + ")";
    return nullptr;
  }
  if (!PragmaInt(db, "PRAGMA user_version", &version)) {
    note_code();
    *error = "cannot read " + path + ": " + sqlite3_errmsg(db);
    return nullptr;
  }
  if (version < 1 || version > kSchemaVersion) {
    *error = path + " has run-store schema version " + std::to_string(version) +
             "; this build reads versions 1 to " + std::to_string(kSchemaVersion);
    return nullptr;
  }
  {
    Statement check(db, "PRAGMA quick_check");
    const int step = check.ok() ? check.Step() : SQLITE_ERROR;
    if (step != SQLITE_ROW) {
      note_code();
      *error = "cannot check " + path + ": " + sqlite3_errmsg(db);
      return nullptr;
    }
    if (check.Bytes(0) != "ok") {
      *error = path + " is corrupt (SQLite quick_check failed: " + check.Bytes(0) + ")";
      return nullptr;
    }
  }
  if ((!read_only &&
       !store->Exec("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;", error)) ||
      !store->LoadInfo(error)) {
    note_code();
    return nullptr;
  }
  store->has_digests_ = version >= kDigestsVersion;
  store->has_validations_ = version >= 3;
  if (!store->has_digests_ && !read_only && !store->AddDigests(error)) return nullptr;
  return store;
}

bool RunStore::LoadInfo(std::string* error) {
  Statement s(db_, "SELECT key, value FROM run");
  if (!s.ok()) {
    *error = path_ + " is not a forage run store: " + s.Error();
    return false;
  }
  int rc;
  int found = 0;
  while ((rc = s.Step()) == SQLITE_ROW) {
    const std::string key = s.Bytes(0), value = s.Bytes(1);
    ++found;
    if (key == "run_id")
      info_.run_id = value;
    else if (key == "config_name")
      info_.config_name = value;
    else if (key == "config_text")
      info_.config_text = value;
    else if (key == "seed")
      info_.seed = std::strtoull(value.c_str(), nullptr, 10);
    else if (key == "build_id")
      info_.build_id = value;
    else if (key == "created_utc")
      info_.created_utc = value;
    else if (key == "other_builds") {
      --found;  // optional: only runs continued by another build have it
      for (size_t start = 0; start < value.size();) {
        const size_t end = std::min(value.find('\n', start), value.size());
        if (end > start) info_.other_builds.push_back(value.substr(start, end - start));
        start = end + 1;
      }
    } else if (key == "fitness_count") {
      --found;  // optional: stores made before it have none
      pb::FitnessCount count;
      if (!pb::FitnessCount_Parse(value, &count)) {
        *error = path_ + ": unknown fitness_count '" + value + "' in the run table";
        return false;
      }
      info_.fitness_count = proto::ToFitnessCount(count);
    } else {
      --found;
    }
  }
  if (rc != SQLITE_DONE) {
    *error = "cannot read the run table of " + path_ + ": " + s.Error();
    return false;
  }
  if (found < 6) {
    *error = path_ + " is not a complete forage run store (run table incomplete)";
    return false;
  }
  return true;
}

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
