#include "run_session.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include "forage/common/cli.h"
#include "forage/common/exit_codes.h"
#include "forage/common/output_file.h"
#include "forage/master/dispatch/worker_keys.h"
#include "forage/master/optimiser/optimiser.h"
#include "forage/master/output/console_progress.h"
#include "forage/master/output/exporters.h"
#include "forage/master/output/progress_log.h"
#include "forage/master/output/terminal.h"
#include "forage/master/run/evolution.h"
#include "forage/proto/convert.h"

namespace forage::master {

namespace {

std::atomic<bool> g_interrupted{false};
void OnSignal(int) { g_interrupted = true; }

// True for tcp endpoints on the loopback interface (and ipc / inproc).
bool IsLoopback(const std::string& endpoint) {
  if (endpoint.rfind("tcp://", 0) != 0) return true;
  const std::string rest = endpoint.substr(6);
  return rest.rfind("127.", 0) == 0 || rest.rfind("localhost:", 0) == 0 ||
         rest.rfind("[::1]:", 0) == 0;
}

// Writes the finished run's exports into its directory; false (each failure
// logged) when any could not be written.
bool WriteExports(RunStore& store, const std::string& dir) {
  bool all = true;
  for (ExportFormat f : {ExportFormat::kJson, ExportFormat::kArgos, ExportFormat::kArgosExperiment,
                         ExportFormat::kCsv}) {
    std::string text, error;
    const std::string path = (std::filesystem::path(dir) / DefaultExportName(f)).string();
    if (!Export(store, f, ExportStyle{}, &text, &error) || !WriteOutputFile(path, text, &error)) {
      spdlog::error("could not write {}: {}", path, error);
      all = false;
    }
  }
  return all;
}

}  // namespace

bool ResultsFit(const pb::ExperimentConfig& config, const SessionOptions& s) {
  const double bytes = proto::EstimatedResultBytes(config, config.ga().trials());
  if (bytes <= static_cast<double>(s.max_message_bytes)) return true;
  std::cerr << "forage-master: a result of " << config.ga().trials() << " trials of "
            << config.robots() << " robots would be about " << static_cast<int64_t>(bytes)
            << " bytes, more than --max-message-bytes " << s.max_message_bytes
            << ": every worker's answer would be dropped; raise it or lower ga.trials\n";
  return false;
}

bool SecureEnough(const SessionOptions& s) {
  if (!s.keys_dir.empty() || s.insecure || IsLoopback(s.bind)) return true;
  std::cerr << "forage-master: binding " << s.bind
            << " without --keys would let any host that reaches it join as a worker and send "
               "results: make keys with `forage-master keygen DIR` and give --keys DIR here and "
               "to every worker, or say --insecure on a network you trust\n";
  return false;
}

void ResolveSession(SessionOptions* s) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // One machine by default: as many one-thread workers as cores; with --bind
  // and no --local-workers, the workers are expected from elsewhere.
  if (s->local_workers < 0) s->local_workers = s->bind_given ? 0 : static_cast<int>(cores);
}

void AddSessionOptions(CLI::App* cmd, SessionOptions* s) {
  cmd->add_option("--local-workers", s->local_workers,
                  "forage-worker processes to start and supervise on this machine (each dead "
                  "one is restarted)")
      ->check(CLI::Range(0, 1024))
      ->default_str("one per core; 0 with --bind");
  cmd->add_option("--worker-threads", s->worker_threads, "Simulation threads of each local worker")
      ->check(CLI::Range(1, 1024));
  cmd->add_option_function<std::string>(
         "--bind",
         [s](const std::string& endpoint) {
           s->bind = endpoint;
           s->bind_given = true;
         },
         "ZeroMQ endpoint to bind, where workers connect (e.g. tcp://0.0.0.0:5555 for workers "
         "on other machines); the bound endpoint is written to RUN_DIR/endpoint")
      ->check(cli::Endpoint(/*wildcard_port=*/true))
      ->default_str("tcp://127.0.0.1:* (loopback, a free port)");
  cmd->add_option("--max-attempts", s->max_attempts,
                  "Distinct proven workers one evaluation may fail on (the worker lost, an "
                  "error reply, an invalid result) before the run stops naming the genome")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--min-task-deadline", s->min_task_deadline_seconds,
                  "Least time a worker is given for one evaluation, seconds; the deadline is "
                  "this plus 5 x the run's median time per trial x the task's trials, per task "
                  "queued ahead, and a task past it is sent to another worker")
      ->check(CLI::Range(0.1, 86400.0));
  CLI::Option* keys =
      cmd->add_option("--keys", s->keys_dir,
                      "Key directory of `forage-master keygen`: admit only workers whose CURVE key "
                      "is in DIR/authorized_workers, and encrypt their traffic")
          ->check(CLI::ExistingDirectory)
          ->default_str("keys made for the run in RUN_DIR/keys (loopback only)");
  cmd->add_flag("--insecure", s->insecure,
                "No authentication or encryption: any process that reaches the endpoint may "
                "join (needed to bind a non-loopback endpoint without --keys)")
      ->excludes(keys);
  cmd->add_flag("--quiet", s->quiet,
                "Print warnings, errors and the result only: no live bar, no per-generation "
                "lines (RUN_DIR/master.log still gets everything)");
  cmd->add_option("--max-message-bytes", s->max_message_bytes,
                  "Largest frame accepted from a worker, bytes; a larger one drops the peer")
      ->check(CLI::Range(int64_t{1024}, int64_t{1} << 40));
}

RunSession::RunSession(RunStore& store, std::string dir, const proto::LoadedConfig& config,
                       const SessionOptions& session)
    : store_(store),
      dir_(std::move(dir)),
      config_(config),
      session_(session),
      params_(RunParams(store, config.proto)),
      workers_log_((std::filesystem::path(dir_) / "workers.log").string()) {}

DispatcherOptions RunSession::DispatcherSettings() {
  DispatcherOptions options;
  options.bind = session_.bind;
  options.run_id = store_.info().run_id;
  options.build_id = proto::BuildId();
  options.config = config_.proto;
  // Spelled out, so that workers score trials by the run's count even where
  // the config leaves it to a profile whose default a later build changed.
  options.config.mutable_model()->set_fitness_count(proto::FromFitnessCount(params_.fitness_count));
  options.book.max_attempts = session_.max_attempts;
  options.book.deadline_floor =
      std::chrono::milliseconds(static_cast<int64_t>(session_.min_task_deadline_seconds * 1000.0));
  options.max_message_bytes = session_.max_message_bytes;
  options.interrupted = [] { return g_interrupted.load(); };
  // With only loopback bound, no worker but the local ones can ever come.
  const bool loopback_only = IsLoopback(session_.bind);
  const int local_count = session_.local_workers;
  options.hopeless = [this, loopback_only, local_count](int live_workers,
                                                        const std::string& stalled) {
    if (!pool_ || !loopback_only) return std::string();
    // Stalled with every local worker up (none is about to restart as a new peer).
    if (live_workers >= local_count && !stalled.empty()) {
      return stalled + ", and only the " + std::to_string(live_workers) +
             " local worker(s) can connect; resume with more --local-workers";
    }
    if (live_workers > 0 || !pool_->Exhausted()) return std::string();
    return "every local worker has died and none will be restarted (limit " +
           std::to_string(pool_->max_restarts()) + " restarts); see their messages in " +
           workers_log_ + ", fix the cause, then resume";
  };
  options.on_turn = [this] {
    if (pool_ && supervising_) pool_->Supervise();
  };
  options.stored = [this](int generation, int individual) -> std::optional<StoredEvaluation> {
    std::optional<EvaluationRecord> r;
    std::string error;
    if (!store_.LoadEvaluation(generation, individual, &r, &error) || !r) return std::nullopt;
    StoredEvaluation e;
    if (!e.genome.ParseFromString(r->genome) || !e.trials.ParseFromString(r->trials)) {
      return std::nullopt;
    }
    e.worker = r->worker;
    return e;
  };
  return options;
}

int RunSession::SetUpKeys(DispatcherOptions* options, std::string* local_keys) {
  std::string error;
  if (!session_.keys_dir.empty()) {
    CurveServer curve;
    if (!LoadServerKeys(session_.keys_dir, &curve, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitBadInput;
    }
    if (session_.local_workers > 0 &&
        !std::filesystem::exists(std::filesystem::path(session_.keys_dir) / "worker.key_secret")) {
      std::cerr << "forage-master: local workers need " << session_.keys_dir
                << "/worker.key_secret (or --local-workers 0)\n";
      return kExitBadInput;
    }
    options->curve = std::move(curve);
    *local_keys = session_.keys_dir;
  } else if (!session_.insecure) {
    // Loopback without keys: keys made for this session, so that other users
    // of this machine cannot join either.
    CurveServer curve;
    if (!MakeRunKeys(dir_, &curve, local_keys, &error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
    options->curve = std::move(curve);
  }
  return kExitOk;
}

int RunSession::Run(bool* started) {
  *started = false;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGUSR1, OnSignal);  // Slurm's warning before the time limit
  {
    std::string log_error;
    const std::string log = (std::filesystem::path(dir_) / "master.log").string();
    if (!AddLogFile(log, &log_error)) spdlog::warn("no log file: {}", log_error);
  }
  DispatcherOptions options = DispatcherSettings();
  std::string local_keys;  // what local workers get as --keys
  if (const int code = SetUpKeys(&options, &local_keys); code != kExitOk) return code;
  std::string error;
  ZmqDispatcher dispatcher(options);
  if (!dispatcher.Start(&error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  if (!options.curve) {
    spdlog::warn(
        "binding {} with --insecure: the endpoint is unauthenticated and unencrypted; any "
        "process that reaches it can join as a worker",
        dispatcher.endpoint());
  }
  const std::string endpoint_file = (std::filesystem::path(dir_) / "endpoint").string();
  if (!WriteOutputFile(endpoint_file, dispatcher.endpoint() + "\n", &error)) {
    spdlog::warn("{}", error);
  }
  // The file says where this master listens: gone when it no longer does
  // (a master killed outright leaves it, and the next one rewrites it).
  const struct RemoveOnReturn {
    const std::string& path;
    ~RemoveOnReturn() {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  } endpoint_guard{endpoint_file};
  spdlog::info("run {} in {}: workers connect to {}{}", store_.info().run_id, dir_,
               dispatcher.endpoint(), local_keys.empty() ? "" : " with --keys " + local_keys);
  if (session_.local_workers > 0) {
    pool_ = std::make_unique<LocalWorkers>(FindWorkerBinary(), dispatcher.endpoint(),
                                           session_.local_workers, session_.worker_threads,
                                           workers_log_, local_keys);
    if (!pool_->Start(&error)) {
      std::cerr << "forage-master: " << error << "\n";
      return kExitRuntime;
    }
  }
  *started = true;
  const auto workers = [&dispatcher] { return dispatcher.live_workers(); };
  ConsoleProgress console(MakeOptimiser(params_, store_.info().seed)->GenerationLimit(), workers);
  ProgressLog progress_log((std::filesystem::path(dir_) / "progress.jsonl").string(), workers);
  RunReportWriter report(store_, dir_);
  ProgressTee progress({&console, &progress_log, &report});
  Evolution evolution(params_, store_.info().seed, store_, dispatcher, &progress);
  // A run with an open dispute about a stored evaluation has not finished:
  // it may yet turn out wrong.
  const bool ok = evolution.Run(&error) && dispatcher.Settle(&error);
  return Finish(ok, error, evolution.generation(), dispatcher, report);
}

int RunSession::Finish(bool ok, const std::string& error, int generation, ZmqDispatcher& dispatcher,
                       RunReportWriter& report) {
  supervising_ = false;
  dispatcher.SayGoodbye(ok ? "run finished" : "master stopping");
  dispatcher.Idle(200);  // let the goodbyes leave before the socket closes
  if (pool_) pool_->StopAll();
  const DispatcherStats& st = dispatcher.stats();
  spdlog::info(
      "tasks sent {}, results accepted {}, duplicates {}, determinism errors {}, disputes "
      "resolved {}, frames dropped {}, results rejected {}, results unassigned {}, deadlines "
      "missed {}, workers lost {}, workers quarantined {}, workers refused {}",
      st.tasks_sent, st.results_accepted, st.duplicates, st.determinism_errors,
      st.disputes_resolved, st.frames_dropped, st.results_rejected, st.results_unassigned,
      st.deadlines_missed, st.workers_lost, st.workers_quarantined, st.workers_refused);
  if (!ok) {
    std::cerr << "forage-master: generation " << generation << ": " << error
              << "\nEverything evaluated so far is stored; continue with: forage-master resume "
              << dir_ << "\n";
    return kExitRuntime;
  }
  if (!WriteExports(store_, dir_)) {
    std::cerr << "forage-master: the run is finished and stored in " << store_.path()
              << ", but its exports could not all be written (see above); write them with "
                 "`forage-master export "
              << dir_ << " --format json --out FILE` (and csv, argos, argos-experiment)\n";
    return kExitRuntime;
  }
  if (std::string why; !WriteRunReplay(store_, dir_, &why)) {
    spdlog::warn("the replay of the best genome was not written: {}", why);
  }
  report.Write();  // with the validation, the exported genome and its replay
  std::cout << "finished: best genome in " << (std::filesystem::path(dir_) / "best.json").string()
            << " (ARGoS loop functions in best.argos.xml, an ARGoS experiment file in "
               "best.experiment.argos, history in history.csv, the run report in "
               "report.html)\n";
  return kExitOk;
}

}  // namespace forage::master
