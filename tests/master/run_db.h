// Reading a run's run.db from a test, read-only, while a master may be writing
// it (WAL mode lets a reader in; the busy timeout covers checkpoints).
#ifndef FORAGE_TESTS_MASTER_RUN_DB_H_
#define FORAGE_TESTS_MASTER_RUN_DB_H_

#include <sqlite3.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace forage::testing {

// One row of the evaluations table, every column.
struct EvaluationRow {
  int generation = 0;
  int individual = 0;
  std::string genome;  // serialized forage.pb.Genome
  double fitness = 0.0;
  std::string trials;  // serialized forage.pb.TrialMetricsList
  std::string worker;
  double seconds = 0.0;

  // What must not depend on who computed it, or when.
  auto Outcome() const { return std::tie(generation, individual, genome, fitness, trials); }
  auto All() const {
    return std::tie(generation, individual, genome, fitness, trials, worker, seconds);
  }
};

class RunDb {
 public:
  // Opens DIR/run.db read-only. Throws when it cannot.
  explicit RunDb(const std::string& run_dir) {
    const std::string path = run_dir + "/run.db";
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw std::runtime_error("cannot open " + path + ": " + message);
    }
    sqlite3_busy_timeout(db_, 10000);
  }
  ~RunDb() { sqlite3_close(db_); }
  RunDb(const RunDb&) = delete;
  RunDb& operator=(const RunDb&) = delete;

  // The single integer a query returns (e.g. a COUNT); throws on an error.
  int64_t Integer(const std::string& sql) {
    sqlite3_stmt* s = Prepare(sql);
    const int rc = sqlite3_step(s);
    const int64_t v = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
    sqlite3_finalize(s);
    if (rc != SQLITE_ROW) throw std::runtime_error("query failed: " + sql);
    return v;
  }

  int EvaluationsOf(int generation) {
    return static_cast<int>(Integer("SELECT COUNT(*) FROM evaluations WHERE generation = " +
                                    std::to_string(generation)));
  }
  int64_t Evaluations() { return Integer("SELECT COUNT(*) FROM evaluations"); }
  // Complete (checkpointed) generations.
  int Generations() { return static_cast<int>(Integer("SELECT COUNT(*) FROM generations")); }

  // Evaluation rows ordered by (generation, individual); all of them, or one
  // generation's. `table` "validations": the validation step's rows instead.
  std::vector<EvaluationRow> Rows(int generation = -1, const std::string& table = "evaluations") {
    std::string sql =
        "SELECT generation, individual, genome, fitness, trials, worker, seconds FROM " + table;
    if (generation >= 0) sql += " WHERE generation = " + std::to_string(generation);
    sql += " ORDER BY generation, individual";
    sqlite3_stmt* s = Prepare(sql);
    std::vector<EvaluationRow> rows;
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      EvaluationRow r;
      r.generation = sqlite3_column_int(s, 0);
      r.individual = sqlite3_column_int(s, 1);
      r.genome = Bytes(s, 2);
      r.fitness = sqlite3_column_double(s, 3);
      r.trials = Bytes(s, 4);
      r.worker = Bytes(s, 5);
      r.seconds = sqlite3_column_double(s, 6);
      rows.push_back(std::move(r));
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) throw std::runtime_error("query failed: " + sql);
    return rows;
  }

 private:
  sqlite3_stmt* Prepare(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
      throw std::runtime_error("cannot prepare " + sql + ": " + sqlite3_errmsg(db_));
    }
    return s;
  }
  static std::string Bytes(sqlite3_stmt* s, int col) {
    const void* p = sqlite3_column_blob(s, col);
    const int n = sqlite3_column_bytes(s, col);
    return p ? std::string(static_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
  }

  sqlite3* db_ = nullptr;
};

// Opens, runs `f(db)` and closes; when run.db is not there (yet) or cannot be
// read at this moment, returns `fallback`. For polling a live run.
template <typename F, typename T>
T QueryRunDb(const std::string& run_dir, F f, T fallback) {
  try {
    RunDb db(run_dir);
    return f(db);
  } catch (const std::exception&) {
    return fallback;
  }
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_MASTER_RUN_DB_H_
