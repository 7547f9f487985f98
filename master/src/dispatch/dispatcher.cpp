#include "forage/master/dispatch/dispatcher.h"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>

#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"

namespace forage::master {

namespace {

TaskBookOptions BookOptions(const DispatcherOptions& o) {
  TaskBookOptions b = o.book;
  b.robots = o.config.robots();
  b.fitness_count = proto::ToModelConstants(o.config.model()).fitness_count;
  return b;
}

}  // namespace

int32_t TrialFitness(const pb::TrialMetrics& trial, sim::FitnessCount count) {
  return count == sim::FitnessCount::kPickups ? trial.pickups() : trial.deliveries();
}

double MeanFitness(const pb::TrialMetricsList& trials, sim::FitnessCount count) {
  if (trials.trials_size() == 0) return 0.0;
  double sum = 0.0;
  for (const pb::TrialMetrics& t : trials.trials()) sum += TrialFitness(t, count);
  return sum / trials.trials_size();
}

double FitnessSd(const pb::TrialMetricsList& trials, sim::FitnessCount count) {
  const int n = trials.trials_size();
  if (n < 2) return 0.0;
  const double mean = MeanFitness(trials, count);
  double sum2 = 0.0;
  for (const pb::TrialMetrics& t : trials.trials()) {
    const double d = TrialFitness(t, count) - mean;
    sum2 += d * d;
  }
  return std::sqrt(sum2 / (n - 1));
}

ZmqDispatcher::ZmqDispatcher(DispatcherOptions options)
    : options_(std::move(options)), book_(BookOptions(options_), options_.stored), ctx_(1) {}

ZmqDispatcher::~ZmqDispatcher() {
  socket_.reset();
  zap_.reset();
  ctx_.close();
}

bool ZmqDispatcher::Start(std::string* error) {
  try {
    if (options_.curve) {
      // The ZAP handler must be bound before the first handshake.
      zap_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::rep);
      zap_->set(zmq::sockopt::linger, 0);
      zap_->bind("inproc://zeromq.zap.01");
    }
    socket_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::router);
    socket_->set(zmq::sockopt::linger, 0);
    socket_->set(zmq::sockopt::router_mandatory, 1);
    socket_->set(zmq::sockopt::maxmsgsize, options_.max_message_bytes);
    if (options_.curve) {
      socket_->set(zmq::sockopt::curve_server, 1);
      socket_->set(zmq::sockopt::curve_secretkey, options_.curve->secret_key);
      socket_->set(zmq::sockopt::zap_domain, "forage");
    }
    socket_->bind(options_.bind);
    endpoint_ = socket_->get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    *error = "cannot bind " + options_.bind + ": " + e.what();
    if (e.num() == EADDRINUSE) {
      *error +=
          " (another process, perhaps another forage-master, listens there: choose another "
          "port, or port * for any free one)";
    }
    socket_.reset();
    return false;
  }
  last_heartbeat_ = SteadyClock::now();
  return true;
}

ZmqDispatcher::Sent ZmqDispatcher::SendTo(const std::string& identity,
                                          const pb::Envelope& envelope) {
  pb::Envelope copy = envelope;
  const std::string bytes = proto::Frame(copy);
  try {
    // With ROUTER_MANDATORY, a full queue is EAGAIN (no value) and a peer
    // that is gone is EHOSTUNREACH (thrown).
    if (!socket_->send(zmq::buffer(identity),
                       zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
      return Sent::kBusy;
    }
    return socket_->send(zmq::buffer(bytes), zmq::send_flags::dontwait) ? Sent::kYes : Sent::kBusy;
  } catch (const zmq::error_t& e) {
    return Sent::kGone;
  }
}

bool ZmqDispatcher::Evaluate(const std::vector<EvalTask>& tasks, const ResultSink& sink,
                             std::string* error) {
  int done = 0;
  const int total = static_cast<int>(tasks.size());
  const ResultSink counted = [&](const EvalResult& r, std::string* sink_error) {
    if (!sink(r, sink_error)) return false;
    if (!r.replaces && options_.on_progress) options_.on_progress(++done, total);
    return true;
  };
  book_.StartBatch(&tasks, &counted);
  std::string failure;
  while (!book_.Complete() && !book_.failed()) {
    if (options_.interrupted && options_.interrupted()) {
      failure = "interrupted";
      break;
    }
    if (options_.hopeless) {
      failure = options_.hopeless(book_.live_workers(), book_.Stalled());
      if (!failure.empty()) break;
    }
    Dispatch();
    Turn(100);
  }
  if (failure.empty() && book_.failed()) failure = book_.error();
  book_.EndBatch();
  if (!failure.empty()) {
    *error = failure;
    return false;
  }
  return true;
}

bool ZmqDispatcher::Settle(std::string* error) {
  if (book_.Settled()) return true;
  spdlog::info("deciding the open disputes about stored evaluations before finishing");
  const std::vector<EvalTask> none;
  return Evaluate(
      none, [](const EvalResult&, std::string*) { return true; }, error);
}

void ZmqDispatcher::Idle(int ms) {
  const auto until = SteadyClock::now() + std::chrono::milliseconds(ms);
  while (SteadyClock::now() < until) {
    if (options_.interrupted && options_.interrupted()) return;
    Turn(50);
  }
}

void ZmqDispatcher::Turn(int timeout_ms) {
  zmq::pollitem_t items[] = {{socket_->handle(), 0, ZMQ_POLLIN, 0},
                             {zap_ ? zap_->handle() : nullptr, 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, zap_ ? 2 : 1, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
  }
  if (zap_ && (items[1].revents & ZMQ_POLLIN)) {
    for (int n = 0; n < 1000 && zap_->get(zmq::sockopt::events) & ZMQ_POLLIN; ++n) Authenticate();
  }
  if (items[0].revents & ZMQ_POLLIN) ReadAll();
  Heartbeats();
  book_.Tick(SteadyClock::now());
  if (options_.on_turn) options_.on_turn();
}

void ZmqDispatcher::Authenticate() {
  std::vector<zmq::message_t> request;
  for (bool more = true; more && request.size() < 16;) {
    zmq::message_t part;
    if (!zap_->recv(part, zmq::recv_flags::dontwait)) return;
    more = part.more();
    request.push_back(std::move(part));
  }
  // version, request id, domain, address, routing id, mechanism, credentials...
  // Only libzmq sends here; a malformed request is still answered (a REP
  // socket must answer before it reads again), with a refusal.
  while (request.size() < 6) request.emplace_back();
  const std::string mechanism = request[5].to_string();
  std::string key;
  if (mechanism == "CURVE" && request.size() >= 7 && request[6].size() == 32) {
    char z85[41];
    zmq_z85_encode(z85, static_cast<const uint8_t*>(request[6].data()), 32);
    key = z85;
  }
  const bool admitted = !key.empty() && options_.curve->authorized.count(key) > 0;
  if (!admitted) {
    ++book_.mutable_stats().workers_refused;
    if (++zap_refusals_logged_ <= 20) {
      spdlog::warn("refused a peer from {}: {}", SanitizeHost(request[3].to_string()),
                   key.empty() ? "it did not authenticate with CURVE"
                               : "its CURVE key " + key + " is not an authorized worker key");
    }
  }
  const std::string status = admitted ? "200" : "400";
  const std::string text = admitted ? "OK" : "not an authorized worker";
  zap_->send(zmq::buffer(std::string("1.0")), zmq::send_flags::sndmore);
  zap_->send(request[1], zmq::send_flags::sndmore);
  zap_->send(zmq::buffer(status), zmq::send_flags::sndmore);
  zap_->send(zmq::buffer(text), zmq::send_flags::sndmore);
  zap_->send(zmq::buffer(admitted ? key : std::string()), zmq::send_flags::sndmore);
  zap_->send(zmq::buffer(std::string()), zmq::send_flags::none);
}

void ZmqDispatcher::ReadAll() {
  for (int n = 0; n < 10000; ++n) {
    zmq::message_t identity;
    if (!socket_->recv(identity, zmq::recv_flags::dontwait)) return;
    std::vector<zmq::message_t> parts;
    bool more = identity.more();
    while (more) {
      zmq::message_t part;
      if (!socket_->recv(part, zmq::recv_flags::dontwait)) break;
      more = part.more();
      parts.push_back(std::move(part));
    }
    if (parts.size() != 1) {
      ++book_.mutable_stats().frames_dropped;
      spdlog::warn("dropped a message of {} frames from peer {}", parts.size(),
                   PeerHex(identity.to_string()));
      continue;
    }
    HandleFrame(identity.to_string(), parts[0].to_string());
    if (book_.failed()) return;
  }
}

void ZmqDispatcher::Refuse(const std::string& identity, pb::ErrorCode code,
                           const std::string& message) {
  pb::Envelope refusal;
  refusal.mutable_error()->set_code(code);
  refusal.mutable_error()->set_message(message);
  if (SendTo(identity, refusal) != Sent::kYes) {
    spdlog::warn("could not send the refusal to peer {}", PeerHex(identity));
  }
}

void ZmqDispatcher::HandleHello(const std::string& identity, const pb::Hello& hello) {
  if (hello.build_id() != options_.build_id) {
    ++book_.mutable_stats().workers_refused;
    spdlog::warn("refused worker {}: build {} (master is {})", SanitizeHost(hello.host()),
                 SanitizeHost(hello.build_id()), options_.build_id);
    Refuse(identity, pb::REFUSED_BUILD,
           "worker build " + SanitizeHost(hello.build_id()) + " differs from the master's build " +
               options_.build_id + "; results would not be bit-identical");
    return;
  }
  const Admission a = book_.Hello(identity, hello.host(), hello.threads(), SteadyClock::now());
  switch (a.kind) {
    case Admission::Kind::kIgnore:
      return;
    case Admission::Kind::kRefuseQuarantined:
      Refuse(identity, pb::REFUSED_QUARANTINED, a.reason);
      return;
    case Admission::Kind::kRefuseFull:
      Refuse(identity, pb::REFUSED_FULL, a.reason);
      return;
    case Admission::Kind::kWelcome:
      break;
  }
  pb::Envelope welcome;
  welcome.mutable_welcome()->set_run_id(options_.run_id);
  welcome.mutable_welcome()->set_heartbeat_ms(options_.heartbeat_ms);
  welcome.mutable_welcome()->set_max_in_flight(a.capacity);
  if (SendTo(identity, welcome) != Sent::kYes) {
    // The worker says hello again when it hears nothing (its liveness limit).
    spdlog::warn("could not send the welcome to worker {}", book_.NameOf(identity));
  }
}

void ZmqDispatcher::HandleFrame(const std::string& identity, const std::string& payload) {
  pb::Envelope envelope;
  bool mismatch = false;
  std::string why;
  if (!proto::Unframe(payload, &envelope, &mismatch, &why)) {
    ++book_.mutable_stats().frames_dropped;
    spdlog::warn("dropped a frame from peer {}: {}", PeerHex(identity), why);
    if (mismatch && envelope.has_hello()) {
      ++book_.mutable_stats().workers_refused;
      Refuse(identity, pb::REFUSED_PROTOCOL,
             "this master speaks protocol version " + std::to_string(proto::kProtocolVersion) +
                 ", the worker " + why);
    }
    return;
  }
  if (envelope.has_hello()) {
    HandleHello(identity, envelope.hello());
    return;
  }
  const SteadyTime now = SteadyClock::now();
  const bool known = book_.Touch(identity, now);
  switch (envelope.body_case()) {
    case pb::Envelope::kResult:
      // Also from a peer that is no longer welcomed (dropped as silent): a
      // late result of a task it held is still checked.
      if (!closing_) book_.Result(identity, envelope.result(), now);
      break;
    case pb::Envelope::kError:
      if (known)
        book_.ErrorReply(identity, envelope.error().task_id(), envelope.error().message(), now);
      break;
    case pb::Envelope::kBye:
      if (known) {
        const auto& ids = envelope.bye().returned_task_ids();
        book_.Bye(identity, std::vector<uint64_t>(ids.begin(), ids.end()), envelope.bye().reason(),
                  now);
      }
      break;
    case pb::Envelope::kHeartbeat:
      break;
    default:
      ++book_.mutable_stats().frames_dropped;
      spdlog::warn("dropped an unexpected message from peer {}", PeerHex(identity));
  }
  if (!known) {
    if (!envelope.has_result()) ++book_.mutable_stats().frames_dropped;
    pb::Envelope e;
    e.mutable_error()->set_code(pb::UNKNOWN_WORKER);
    e.mutable_error()->set_message("say hello first");
    // Best effort: a peer that cannot be reached here is not a worker to drop.
    SendTo(identity, e);
  }
}

void ZmqDispatcher::Dispatch() {
  // A worker that cannot be reached drops out, and its tasks go back to the
  // queue: ask again until everything assigned was sent.
  for (int round = 0; round < 64; ++round) {
    const std::vector<Assignment> assignments = book_.Assign(SteadyClock::now());
    if (assignments.empty()) return;
    bool all_sent = true;
    std::set<std::string> gone;
    for (const Assignment& a : assignments) {
      const EvalTask& task = *a.task;
      if (gone.count(a.identity)) continue;  // its tasks went back with it
      pb::Envelope envelope;
      pb::Task* t = envelope.mutable_task();
      t->set_task_id(proto::TaskId(task.generation, task.individual));
      t->set_run_id(options_.run_id);
      t->set_generation(task.generation);
      t->set_individual(task.individual);
      *t->mutable_genome() = task.genome;
      for (uint64_t s : task.seeds) t->add_trial_seeds(s);
      *t->mutable_config() = options_.config;
      switch (SendTo(a.identity, envelope)) {
        case Sent::kYes:
          break;
        case Sent::kBusy:
          book_.Unsent(a.identity, t->task_id());
          all_sent = false;
          break;
        case Sent::kGone:
          book_.Unreachable(a.identity, SteadyClock::now());
          gone.insert(a.identity);
          all_sent = false;
          break;
      }
    }
    if (all_sent) return;
  }
}

void ZmqDispatcher::Heartbeats() {
  // After the goodbyes the workers are leaving, as told: one found gone by a
  // heartbeat then is not lost (a clean run's log used to say "unreachable"
  // and "workers lost 2" when a beat fell in the last 200 ms).
  if (closing_) return;
  const SteadyTime now = SteadyClock::now();
  if (now - last_heartbeat_ < std::chrono::milliseconds(options_.heartbeat_ms)) return;
  last_heartbeat_ = now;
  pb::Envelope beat;
  beat.mutable_heartbeat();
  for (const std::string& identity : book_.worker_identities()) {
    if (SendTo(identity, beat) == Sent::kGone) book_.Unreachable(identity, now);
  }
}

void ZmqDispatcher::SayGoodbye(const std::string& reason) {
  // The run's outcome is settled: a result that comes now (one that could
  // open a dispute) is not looked at.
  closing_ = true;
  pb::Envelope bye;
  bye.mutable_bye()->set_reason(reason);
  // Best effort: a worker that misses it finds out when its heartbeats go unanswered.
  for (const std::string& identity : book_.worker_identities()) {
    SendTo(identity, bye);
  }
}

}  // namespace forage::master
