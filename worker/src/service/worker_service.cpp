#include "forage/worker/service/worker_service.h"

#include <netdb.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "forage/common/cli.h"
#include "forage/common/exit_codes.h"
#include "forage/proto/config_loader.h"
#include "forage/proto/curve_keys.h"
#include "forage/proto/protocol.h"
#include "forage/worker/cli/man_pages.h"
#include "forage/worker/trials/metrics_proto.h"
#include "forage/worker/trials/parallel_trials.h"
#include "forage/worker/trials/trial_executor.h"

namespace forage::worker {

namespace {

// Why a tcp:// endpoint's host cannot be reached by name ("host nohost.invalid
// does not resolve: Name or service not known"), or "" when it resolves (or
// is not a tcp endpoint, or is an address).
std::string UnresolvedHost(const std::string& endpoint) {
  const std::string scheme = "tcp://";
  if (endpoint.rfind(scheme, 0) != 0) return "";
  const size_t colon = endpoint.rfind(':');
  if (colon == std::string::npos || colon < scheme.size()) return "";
  std::string host = endpoint.substr(scheme.size(), colon - scheme.size());
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (found) freeaddrinfo(found);
  if (rc == 0) return "";
  return "host " + host + " does not resolve: " + gai_strerror(rc) + "; check --connect";
}

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

int64_t MsSince(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t).count();
}

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

// The validated, converted config of the last task, reused while tasks carry
// the same config bytes.
struct ConfigCache {
  std::string bytes;
  proto::LoadedConfig loaded;
};

enum class SessionEnd { kContinue, kStop, kReconnect, kRefused, kMasterLeft };

class Session {
 public:
  Session(zmq::context_t& ctx, const WorkerOptions& options, TrialExecutor& executor,
          const std::string& name)
      : socket_(ctx, zmq::socket_type::dealer),
        options_(options),
        executor_(executor),
        name_(name) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, proto::kMaxMessageBytes);
    socket_.set(zmq::sockopt::reconnect_ivl, options.reconnect_initial_ms);
    socket_.set(zmq::sockopt::reconnect_ivl_max, options.reconnect_max_ms);
    if (!options.server_public_key.empty()) {
      socket_.set(zmq::sockopt::curve_serverkey, options.server_public_key);
      socket_.set(zmq::sockopt::curve_publickey, options.public_key);
      socket_.set(zmq::sockopt::curve_secretkey, options.secret_key);
    }
    socket_.connect(options.endpoint);
  }

  SessionEnd Serve() {
    SendHello();
    last_heard_ = Clock::now();
    last_sent_ = Clock::now();
    for (;;) {
      if (g_stop) return SessionEnd::kStop;
      zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0},
                                 {nullptr, executor_.notify_fd(), ZMQ_POLLIN, 0}};
      const int64_t wait = std::max<int64_t>(1, options_.heartbeat_ms - MsSince(last_sent_));
      try {
        zmq::poll(items, 2, std::chrono::milliseconds(std::min<int64_t>(wait, 200)));
      } catch (const zmq::error_t& e) {
        if (e.num() != EINTR) throw;
        continue;
      }
      if (items[1].revents & ZMQ_POLLIN) SendCompleted();
      if (items[0].revents & ZMQ_POLLIN) {
        const SessionEnd end = ReadAll();
        if (end != SessionEnd::kContinue) return end;
      }
      if (MsSince(last_sent_) >= options_.heartbeat_ms) {
        pb::Envelope beat;
        beat.mutable_heartbeat();
        Send(beat);
      }
      if (MsSince(last_heard_) > static_cast<int64_t>(options_.liveness) * options_.heartbeat_ms) {
        const size_t dropped = executor_.CancelAll().size();
        const std::string unresolved = welcomed_ ? "" : UnresolvedHost(options_.endpoint);
        spdlog::warn("master at {} silent for {} ms; dropping {} task(s) and reconnecting{}",
                     options_.endpoint, MsSince(last_heard_), dropped,
                     welcomed_             ? ""
                     : !unresolved.empty() ? " (never welcomed: " + unresolved + ")"
                     : options_.server_public_key.empty()
                         ? " (never welcomed: is a master running there? If it uses CURVE "
                           "keys, as it does by default, start this worker with --keys DIR)"
                         : " (never welcomed: is a master running there, and are these the "
                           "keys it authorizes?)");
        return SessionEnd::kReconnect;
      }
    }
  }

  // Hands the unfinished tasks back and says goodbye.
  void Leave(const std::string& reason) {
    pb::Envelope bye;
    bye.mutable_bye()->set_reason(reason);
    for (uint64_t id : executor_.CancelAll()) bye.mutable_bye()->add_returned_task_ids(id);
    Send(bye);
    // Linger 0 would discard the goodbye on close; give it a moment to leave.
    socket_.set(zmq::sockopt::linger, 1000);
  }

  bool welcomed() const { return welcomed_; }

 private:
  void SendHello() {
    pb::Envelope hello;
    pb::Hello* h = hello.mutable_hello();
    h->set_build_id(proto::BuildId());
    h->set_threads(executor_.threads());
    h->set_host(name_);
    h->set_pid(static_cast<int>(getpid()));
    Send(hello);
  }

  void Send(pb::Envelope& envelope) {
    const std::string bytes = proto::Frame(envelope);
    if (!socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait)) {
      spdlog::debug("send queue full; message dropped");
    }
    last_sent_ = Clock::now();
  }

  void SendError(uint64_t task_id, pb::ErrorCode code, const std::string& message) {
    pb::Envelope e;
    e.mutable_error()->set_task_id(task_id);
    e.mutable_error()->set_code(code);
    e.mutable_error()->set_message(message);
    Send(e);
  }

  // Reads every message waiting on the socket.
  SessionEnd ReadAll() {
    for (;;) {
      zmq::message_t msg;
      if (!socket_.recv(msg, zmq::recv_flags::dontwait)) return SessionEnd::kContinue;
      bool extra = false;
      for (bool more = msg.more(); more;) {  // one frame per message; drain anything else
        zmq::message_t rest;
        if (!socket_.recv(rest, zmq::recv_flags::dontwait)) break;
        extra = true;
        more = rest.more();
      }
      if (extra) {
        spdlog::warn("dropped a multi-frame message from the master");
        continue;
      }
      pb::Envelope envelope;
      bool mismatch = false;
      std::string why;
      if (!proto::Unframe(msg.to_string_view(), &envelope, &mismatch, &why)) {
        spdlog::warn("dropped a message from the master: {}", why);
        continue;
      }
      last_heard_ = Clock::now();
      const SessionEnd end = Handle(envelope);
      if (end != SessionEnd::kContinue) return end;
    }
  }

  SessionEnd Handle(const pb::Envelope& envelope) {
    switch (envelope.body_case()) {
      case pb::Envelope::kWelcome:
        welcomed_ = true;
        spdlog::info("connected to {} (run {})", options_.endpoint, envelope.welcome().run_id());
        break;
      case pb::Envelope::kTask:
        HandleTask(envelope.task());
        break;
      case pb::Envelope::kError: {
        const pb::Error& e = envelope.error();
        if (e.code() == pb::REFUSED_PROTOCOL || e.code() == pb::REFUSED_BUILD ||
            e.code() == pb::REFUSED_QUARANTINED) {
          spdlog::error("the master refused this worker: {}", e.message());
          return SessionEnd::kRefused;
        }
        if (e.code() == pb::REFUSED_FULL) {
          spdlog::warn("the master is full ({}); trying again later", e.message());
          return SessionEnd::kReconnect;
        }
        if (e.code() == pb::UNKNOWN_WORKER) {
          // The master restarted and does not know us: start over.
          executor_.CancelAll();
          SendHello();
        } else {
          spdlog::warn("master reports: {}", e.message());
        }
        break;
      }
      case pb::Envelope::kBye:
        spdlog::info("master left: {}", envelope.bye().reason());
        executor_.CancelAll();
        return SessionEnd::kMasterLeft;
      case pb::Envelope::kHeartbeat:
        break;
      default:
        spdlog::warn("ignored an unexpected message from the master");
    }
    return SessionEnd::kContinue;
  }

  void HandleTask(const pb::Task& task) {
    const uint64_t id = task.task_id();
    if (!task.has_config() || !task.has_genome() || task.trial_seeds_size() < 1 ||
        task.trial_seeds_size() > proto::kMaxTrialsPerTask ||
        id != proto::TaskId(task.generation(), task.individual()) || task.generation() < 0 ||
        task.individual() < 0) {
      SendError(id, pb::BAD_TASK,
                "malformed task " + std::to_string(id) + ": needs a config, a genome, 1.." +
                    std::to_string(proto::kMaxTrialsPerTask) +
                    " trial seeds and task_id = (generation << 32) | individual");
      return;
    }
    const std::string config_bytes = task.config().SerializeAsString();
    if (config_bytes != cache_.bytes) {
      std::vector<proto::ConfigError> errors;
      proto::LoadedConfig loaded;
      if (!proto::LoadExperimentMessage(task.config(), "task config", &loaded, &errors)) {
        SendError(
            id, pb::BAD_TASK,
            "task " + std::to_string(id) + ": invalid config:\n" + proto::FormatErrors(errors));
        return;
      }
      cache_.bytes = config_bytes;
      cache_.loaded = std::move(loaded);
    }
    const sim::Genome genome = proto::ToGenome(task.genome());
    const std::vector<sim::ConfigProblem> problems = sim::Validate(genome, cache_.loaded.bounds);
    if (!problems.empty()) {
      std::string message = "task " + std::to_string(id) + ": invalid genome:";
      for (const sim::ConfigProblem& p : problems) message += " " + p.field + " " + p.message + ";";
      SendError(id, pb::BAD_TASK, message);
      return;
    }
    const std::vector<uint64_t> seeds(task.trial_seeds().begin(), task.trial_seeds().end());
    executor_.Submit(id, cache_.loaded.trial, genome, seeds);
  }

  void SendCompleted() {
    for (CompletedTask& done : executor_.TakeCompleted()) {
      if (options_.task_delay_ms > 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(options_.task_delay_ms));
      }
      std::string failure;
      for (const sim::TrialResult& t : done.trials) {
        if (!t.ok()) failure = t.error;
      }
      if (!failure.empty()) {
        SendError(done.task_id, pb::TRIAL_FAILED, failure);
        continue;
      }
      pb::Envelope envelope;
      pb::Result* r = envelope.mutable_result();
      r->set_task_id(done.task_id);
      r->set_generation(proto::TaskGeneration(done.task_id));
      r->set_individual(proto::TaskIndividual(done.task_id));
      double sum = 0.0;
      for (size_t i = 0; i < done.trials.size(); ++i) {
        sum += done.trials[i].metrics.Fitness(done.fitness_count);
        ToProto(done.trials[i].metrics, done.seeds[i], r->add_trials());
      }
      r->set_fitness(sum / static_cast<double>(done.trials.size()));
      r->set_seconds(done.seconds);
      Send(envelope);
    }
  }

  zmq::socket_t socket_;
  const WorkerOptions& options_;
  TrialExecutor& executor_;
  std::string name_;
  ConfigCache cache_;
  bool welcomed_ = false;
  Clock::time_point last_heard_, last_sent_;
};

// Sleeps up to `ms`, waking early on a stop signal.
void InterruptibleSleep(int ms) {
  const auto until = Clock::now() + std::chrono::milliseconds(ms);
  while (!g_stop && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace

int RunWorker(const WorkerOptions& options) {
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  const int threads = options.threads > 0 ? options.threads : DefaultThreadCount();
  const std::string name =
      options.name.empty() ? HostName() + ":" + std::to_string(getpid()) : options.name;
  TrialExecutor executor(threads);
  zmq::context_t ctx(1);
  int backoff = options.reconnect_initial_ms;
  spdlog::info("forage-worker {} ({} threads, build {}) evaluates for the master at {}", name,
               threads, proto::BuildId(), options.endpoint);
  // Said at once, not after the first silence; the worker still retries, as
  // the name may resolve later (a cluster's DNS, a master not yet up).
  if (const std::string why = UnresolvedHost(options.endpoint); !why.empty()) {
    spdlog::error("{}", why);
  }
  for (;;) {
    Session session(ctx, options, executor, name);
    const SessionEnd end = session.Serve();
    switch (end) {
      case SessionEnd::kStop:
        session.Leave("worker stopped by a signal");
        spdlog::info("stopped by a signal; unfinished tasks handed back");
        return kExitOk;
      case SessionEnd::kRefused:
        return kExitRuntime;
      case SessionEnd::kMasterLeft:
        if (options.exit_when_master_leaves) return kExitOk;
        backoff = options.reconnect_initial_ms;
        break;
      case SessionEnd::kContinue:
      case SessionEnd::kReconnect:
        if (session.welcomed()) backoff = options.reconnect_initial_ms;
        break;
    }
    spdlog::info("reconnecting to {} in {} ms", options.endpoint, backoff);
    InterruptibleSleep(backoff);
    if (g_stop) return kExitOk;
    if (end == SessionEnd::kReconnect && !session.welcomed()) {
      backoff = std::min(backoff * 2, options.reconnect_max_ms);
    }
  }
}

int ForageWorkerMain(int argc, char** argv) {
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] [worker] %v");
  WorkerOptions options;
  std::unique_ptr<CLI::App> app = cli::NewApp(
      "forage-worker",
      "forage-worker: serves a forage-master's evaluations over ZeroMQ. Connects to the "
      "master's endpoint, runs each task's trials on its threads and sends the results back; "
      "reconnects with back-off (1 s doubling to 32 s) whenever the master is away.",
      "forage-worker " + proto::BuildId(), WorkerManSections());
  app->add_option("--connect", options.endpoint,
                  "The master's endpoint, e.g. tcp://master-host:5555 (the master prints it "
                  "and writes it to RUN_DIR/endpoint)")
      ->required()
      ->check(cli::Endpoint(/*wildcard_port=*/false));
  app->add_option("--threads", options.threads,
                  "Simulation threads, one trial each at a time; 0 = one per core")
      ->check(CLI::Range(0, 4096));
  app->add_option("--name", options.name,
                  "The name this worker gives the master in its logs and stores: up to 64 "
                  "letters, digits and . _ - : @ + /")
      ->default_str("HOST:PID")
      ->check(CLI::Validator(
          [](std::string& name) -> std::string {
            // The master stores names in run.db and writes them into CSV exports:
            // refused here, rather than stored mangled.
            const bool plain = !name.empty() && name.size() <= 64 &&
                               std::all_of(name.begin(), name.end(), [](unsigned char c) {
                                 return std::isalnum(c) || std::strchr("._-:@+/", c) != nullptr;
                               });
            return plain ? ""
                         : "'" + name +
                               "' is not a plain name: use up to 64 letters, digits "
                               "and . _ - : @ + /";
          },
          "NAME"));
  app->add_flag("--exit-when-done", options.exit_when_master_leaves,
                "Exit when the master says goodbye (its run finished, or it was stopped and "
                "will be resumed), instead of waiting for the next master at the endpoint");
  std::string keys_dir, server_key_file, key_file;
  app->add_option("--keys", keys_dir,
                  "Key directory made by `forage-master keygen` (or RUN_DIR/keys of a run on "
                  "this machine): connect with CURVE as DIR/worker.key_secret, trusting "
                  "DIR/master.key")
      ->check(CLI::ExistingDirectory)
      ->default_str("none: a plain connection (for a master run with --insecure)");
  app->add_option("--server-key", server_key_file,
                  "The master's public certificate (instead of DIR/master.key)")
      ->check(CLI::ExistingFile)
      ->default_str("DIR/master.key of --keys");
  app->add_option("--key", key_file,
                  "This worker's secret certificate (instead of DIR/worker.key_secret)")
      ->check(CLI::ExistingFile)
      ->default_str("DIR/worker.key_secret of --keys");
  app->add_option("--heartbeat-ms", options.heartbeat_ms,
                  "Heartbeat interval, ms; a testing aid (the master expects 1000)")
      ->check(CLI::Range(10, 60000))
      ->group("Testing aids");
  app->add_option("--task-delay-ms", options.task_delay_ms,
                  "Hold each result this long before sending it, ms; a testing aid")
      ->check(CLI::Range(0, 60000))
      ->group("Testing aids");
  if (const int code = cli::Parse(*app, argc, argv); code >= 0) return code;
  if (!keys_dir.empty() || !server_key_file.empty() || !key_file.empty()) {
    if (keys_dir.empty() && (server_key_file.empty() || key_file.empty())) {
      fprintf(stderr, "forage-worker: --server-key and --key go together (or give --keys DIR)\n");
      return kExitBadInput;
    }
    if (server_key_file.empty()) server_key_file = keys_dir + "/master.key";
    if (key_file.empty()) key_file = keys_dir + "/worker.key_secret";
    proto::CurveKeyPair server, mine;
    std::string error;
    if (!proto::ReadCurveCertificate(server_key_file, /*need_secret=*/false, &server, &error) ||
        !proto::ReadCurveCertificate(key_file, /*need_secret=*/true, &mine, &error)) {
      fprintf(stderr, "forage-worker: %s\n", error.c_str());
      return kExitBadInput;
    }
    options.server_public_key = server.public_key;
    options.public_key = mine.public_key;
    options.secret_key = mine.secret_key;
  }
  try {
    return RunWorker(options);
  } catch (const zmq::error_t& e) {
    // A malformed or unreachable endpoint is bad input; anything else at run time is not.
    fprintf(stderr, "forage-worker: %s (endpoint %s)\n", e.what(), options.endpoint.c_str());
    return e.num() == EINVAL || e.num() == EPROTONOSUPPORT || e.num() == ENODEV ? kExitBadInput
                                                                                : kExitRuntime;
  } catch (const std::exception& e) {
    fprintf(stderr, "forage-worker: %s\n", e.what());
    return kExitRuntime;
  }
}

}  // namespace forage::worker
