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

#include "forage/master/store/run_store.h"
#include "forage/proto/convert.h"
#include "forage/sim_core/rng.h"
#include "row_digest.h"
#include "run_store_schema.h"
#include "run_store_tables.h"
#include "sqlite_statement.h"

namespace forage::master {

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

// The SQLite handle of `path` (run.db in `dir`): read-write, or read-only in
// the way the directory allows. Null with *error when it cannot be opened.
sqlite3* OpenDatabase(const std::string& dir, const std::string& path, bool read_only,
                      std::string* error) {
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
  return db;
}

}  // namespace

std::unique_ptr<RunStore> RunStore::OpenAs(const std::string& dir, bool read_only,
                                           std::string* error, int* sqlite_code) {
  const std::string path = DbPath(dir);
  if (!std::filesystem::exists(path)) {
    *error = path + " does not exist: " + dir + " is not a run directory (start one with `evolve`)";
    return nullptr;
  }
  sqlite3* db = OpenDatabase(dir, path, read_only, error);
  if (!db) return nullptr;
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

}  // namespace forage::master
