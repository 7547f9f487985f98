// One session of a run: what `evolve` and `resume` share once the run store
// is open. It binds the dispatcher (with CURVE keys unless told otherwise),
// starts and supervises local workers, drives the Evolution to its end and
// writes the finished run's exports, replay and report.
#ifndef FORAGE_MASTER_CLI_RUN_SESSION_H_
#define FORAGE_MASTER_CLI_RUN_SESSION_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "forage/master/dispatch/dispatcher.h"
#include "forage/master/dispatch/local_workers.h"
#include "forage/master/optimiser/ga.h"
#include "forage/master/output/run_report.h"
#include "forage/master/store/run_store.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/protocol.h"

namespace forage::master {

// What evolve and resume were asked for on the command line.
struct SessionOptions {
  int64_t max_message_bytes = proto::kMaxMessageBytes;
  int local_workers = -1;  // < 0: one per core, or 0 with --bind
  int worker_threads = 1;
  std::string bind = "tcp://127.0.0.1:*";
  bool bind_given = false;
  int max_attempts = 3;
  double min_task_deadline_seconds = 30.0;
  std::string keys_dir;   // --keys: a key directory of `keygen`
  bool insecure = false;  // --insecure: no CURVE at all
  bool quiet = false;
};

// The flags evolve and resume share, into `s`.
void AddSessionOptions(CLI::App* cmd, SessionOptions* s);
// After parsing: the defaults that depend on other flags.
void ResolveSession(SessionOptions* s);
// Whether a result of the config fits in the largest frame the master takes;
// prints why not.
bool ResultsFit(const pb::ExperimentConfig& config, const SessionOptions& s);
// Refuses a session that would let any host that reaches its endpoint join
// as a worker, unless the user asked for exactly that; prints why.
bool SecureEnough(const SessionOptions& s);

class RunSession {
 public:
  // `store`, `config` and `session` must outlive the session.
  RunSession(RunStore& store, std::string dir, const proto::LoadedConfig& config,
             const SessionOptions& session);

  // Runs (or continues) the evolution to its end; returns the exit code.
  // *started says whether it got as far as evaluating (the endpoint bound
  // and the local workers started).
  int Run(bool* started);

 private:
  // The dispatcher's settings, CURVE aside.
  DispatcherOptions DispatcherSettings();
  // The CURVE keys of the session into *options (and what local workers get
  // as --keys into *local_keys); an exit code other than kExitOk on failure.
  int SetUpKeys(DispatcherOptions* options, std::string* local_keys);
  // After the evolution: the goodbyes, the counters, and the finished run's files.
  int Finish(bool ok, const std::string& error, int generation, ZmqDispatcher& dispatcher,
             RunReportWriter& report);

  RunStore& store_;
  const std::string dir_;
  const proto::LoadedConfig& config_;
  const SessionOptions& session_;
  const GaParams params_;
  const std::string workers_log_;
  std::unique_ptr<LocalWorkers> pool_;
  bool supervising_ = true;  // restart dead local workers while the run goes on
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_CLI_RUN_SESSION_H_
