#include "forage/master/dispatcher.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"

namespace forage::master {

struct ZmqDispatcher::Worker {
  std::string identity;
  std::string name;
  int threads = 1;
  int capacity = 2;
  Clock::time_point last_seen;
  std::set<uint64_t> in_flight;
};

struct ZmqDispatcher::Batch {
  const std::vector<EvalTask>* tasks = nullptr;
  const ResultSink* sink = nullptr;
  std::map<uint64_t, size_t> index;  // task id -> position in *tasks
  std::vector<int> attempts;
  std::vector<uint8_t> done;
  std::vector<std::string> accepted;  // serialized trials of accepted results
  std::vector<std::string> last_error;
  std::deque<size_t> queue;  // positions waiting for a worker
  int done_count = 0;
  bool failed = false;
  std::string error;
};

namespace {

std::string Identity(const std::string& id) {
  std::string hex;
  static const char* digits = "0123456789abcdef";
  for (unsigned char c : id) {
    hex += digits[c >> 4];
    hex += digits[c & 15];
  }
  return hex;
}

// "pss=0.5 prn=0.001 ...": every gene, exactly.
std::string GenomeText(const pb::Genome& g) {
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(g, genes);
  std::string text;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s=%.17g", i == 0 ? "" : " ", sim::kGenes[i].name, genes[i]);
    text += buf;
  }
  return text;
}

// Checks what a result claims against its task: one trial per seed, sane
// numbers, and the fitness the trials give.
bool ValidResult(const pb::Result& r, const EvalTask& task, int robots, std::string* why) {
  if (r.trials_size() != static_cast<int>(task.seeds.size())) {
    *why = "has " + std::to_string(r.trials_size()) + " trials, task has " +
           std::to_string(task.seeds.size());
    return false;
  }
  for (int i = 0; i < r.trials_size(); ++i) {
    if (r.trials(i).seed() != task.seeds[static_cast<size_t>(i)]) {
      *why = "trial " + std::to_string(i) + " ran with seed " + std::to_string(r.trials(i).seed()) +
             ", the task's is " + std::to_string(task.seeds[static_cast<size_t>(i)]);
      return false;
    }
  }
  for (const pb::TrialMetrics& t : r.trials()) {
    if (t.deliveries() < 0 || t.pickups() < t.deliveries() || t.robot_count() != robots ||
        !std::isfinite(t.collision_seconds()) || !std::isfinite(t.travel_seconds()) ||
        !std::isfinite(t.search_seconds())) {
      *why = "has a trial with impossible metrics";
      return false;
    }
  }
  if (!std::isfinite(r.fitness())) {
    *why = "has a non-finite fitness";
    return false;
  }
  pb::TrialMetricsList list;
  *list.mutable_trials() = r.trials();
  if (MeanDeliveries(list) != r.fitness()) {
    *why = "claims fitness " + std::to_string(r.fitness()) + " but its trials give " +
           std::to_string(MeanDeliveries(list));
    return false;
  }
  return true;
}

// A result's trials as the bytes that are stored and compared.
std::string TrialBytes(const pb::Result& r) {
  pb::TrialMetricsList list;
  *list.mutable_trials() = r.trials();
  return list.SerializeAsString();
}

}  // namespace

double MeanDeliveries(const pb::TrialMetricsList& trials) {
  if (trials.trials_size() == 0) return 0.0;
  double sum = 0.0;
  for (const pb::TrialMetrics& t : trials.trials()) sum += t.deliveries();
  return sum / trials.trials_size();
}

ZmqDispatcher::ZmqDispatcher(DispatcherOptions options) : options_(std::move(options)), ctx_(1) {}

ZmqDispatcher::~ZmqDispatcher() {
  socket_.reset();
  ctx_.close();
}

bool ZmqDispatcher::Start(std::string* error) {
  try {
    socket_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::router);
    socket_->set(zmq::sockopt::linger, 0);
    socket_->set(zmq::sockopt::router_mandatory, 1);
    socket_->set(zmq::sockopt::maxmsgsize, options_.max_message_bytes);
    socket_->bind(options_.bind);
    endpoint_ = socket_->get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    *error = "cannot bind " + options_.bind + ": " + e.what();
    socket_.reset();
    return false;
  }
  last_heartbeat_ = Clock::now();
  return true;
}

int ZmqDispatcher::live_threads() const {
  int n = 0;
  for (const auto& [id, w] : workers_) n += w->threads;
  return n;
}

bool ZmqDispatcher::SendTo(const std::string& identity, pb::Envelope& envelope) {
  const std::string bytes = proto::Frame(envelope);
  try {
    if (!socket_->send(zmq::buffer(identity),
                       zmq::send_flags::sndmore | zmq::send_flags::dontwait)) {
      return false;
    }
    return socket_->send(zmq::buffer(bytes), zmq::send_flags::dontwait).has_value();
  } catch (const zmq::error_t& e) {
    // ROUTER_MANDATORY: the peer is gone (EHOSTUNREACH).
    return false;
  }
}

bool ZmqDispatcher::Evaluate(const std::vector<EvalTask>& tasks, const ResultSink& sink,
                             std::string* error) {
  Batch batch;
  batch.tasks = &tasks;
  batch.sink = &sink;
  batch.attempts.assign(tasks.size(), 0);
  batch.done.assign(tasks.size(), 0);
  batch.accepted.assign(tasks.size(), std::string());
  batch.last_error.assign(tasks.size(), std::string());
  for (size_t i = 0; i < tasks.size(); ++i) {
    batch.index[proto::TaskId(tasks[i].generation, tasks[i].individual)] = i;
    batch.queue.push_back(i);
  }
  while (batch.done_count < static_cast<int>(tasks.size()) && !batch.failed) {
    if (options_.interrupted && options_.interrupted()) {
      *error = "interrupted";
      return false;
    }
    if (options_.hopeless) {
      if (std::string why = options_.hopeless(live_workers()); !why.empty()) {
        batch.failed = true;
        batch.error = std::move(why);
        break;
      }
    }
    Dispatch(&batch);
    Turn(&batch, 100);
  }
  // Tasks still queued on workers belong to this batch only: forget them.
  for (auto& [id, w] : workers_) w->in_flight.clear();
  if (batch.failed) {
    *error = batch.error;
    return false;
  }
  return true;
}

void ZmqDispatcher::Idle(int ms) {
  const auto until = Clock::now() + std::chrono::milliseconds(ms);
  while (Clock::now() < until) {
    if (options_.interrupted && options_.interrupted()) return;
    Turn(nullptr, 50);
  }
}

void ZmqDispatcher::Turn(Batch* batch, int timeout_ms) {
  zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
  try {
    zmq::poll(&item, 1, std::chrono::milliseconds(timeout_ms));
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
  }
  if (item.revents & ZMQ_POLLIN) ReadAll(batch);
  Heartbeats(batch);
  ReapSilent(batch);
  if (options_.on_turn) options_.on_turn();
}

void ZmqDispatcher::ReadAll(Batch* batch) {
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
      ++stats_.frames_dropped;
      spdlog::warn("dropped a message of {} frames from peer {}", parts.size(),
                   Identity(identity.to_string()));
      continue;
    }
    HandleFrame(identity.to_string(), parts[0].to_string(), batch);
    if (batch && batch->failed) return;
  }
}

void ZmqDispatcher::HandleFrame(const std::string& identity, const std::string& payload,
                                Batch* batch) {
  pb::Envelope envelope;
  bool mismatch = false;
  std::string why;
  if (!proto::Unframe(payload, &envelope, &mismatch, &why)) {
    ++stats_.frames_dropped;
    spdlog::warn("dropped a frame from peer {}: {}", Identity(identity), why);
    if (mismatch && envelope.has_hello()) {
      ++stats_.workers_refused;
      pb::Envelope refusal;
      refusal.mutable_error()->set_code(pb::REFUSED_PROTOCOL);
      refusal.mutable_error()->set_message("this master speaks protocol version " +
                                           std::to_string(proto::kProtocolVersion) +
                                           ", the worker " + why);
      if (!SendTo(identity, refusal)) {
        spdlog::warn("could not send the refusal to peer {}", Identity(identity));
      }
    }
    return;
  }
  auto it = workers_.find(identity);
  if (envelope.has_hello()) {
    const pb::Hello& hello = envelope.hello();
    if (hello.build_id() != options_.build_id) {
      ++stats_.workers_refused;
      spdlog::warn("refused worker {}: build {} (master is {})", hello.host(), hello.build_id(),
                   options_.build_id);
      pb::Envelope refusal;
      refusal.mutable_error()->set_code(pb::REFUSED_BUILD);
      refusal.mutable_error()->set_message("worker build " + hello.build_id() +
                                           " differs from the master's build " + options_.build_id +
                                           "; results would not be bit-identical");
      if (!SendTo(identity, refusal)) {
        spdlog::warn("could not send the refusal to peer {}", Identity(identity));
      }
      return;
    }
    if (it == workers_.end()) {
      auto w = std::make_unique<Worker>();
      w->identity = identity;
      worker_order_.push_back(identity);
      it = workers_.emplace(identity, std::move(w)).first;
      ++stats_.workers_welcomed;
    }
    Worker& w = *it->second;
    w.name = hello.host().empty() ? Identity(identity) : hello.host();
    w.threads = std::clamp(hello.threads(), 1, 4096);
    w.capacity = std::clamp(2 * w.threads, 2, 256);
    w.last_seen = Clock::now();
    pb::Envelope welcome;
    welcome.mutable_welcome()->set_run_id(options_.run_id);
    welcome.mutable_welcome()->set_heartbeat_ms(options_.heartbeat_ms);
    welcome.mutable_welcome()->set_max_in_flight(w.capacity);
    if (!SendTo(identity, welcome)) {
      // The worker says hello again when it hears nothing (its liveness limit).
      spdlog::warn("could not send the welcome to worker {}", w.name);
    }
    spdlog::info("worker {} joined ({} threads); {} worker(s)", w.name, w.threads, workers_.size());
    return;
  }
  if (it == workers_.end()) {
    // A peer that has not said hello (or was dropped as silent and has not
    // said it again). Its result is never accepted, but when the task is
    // already evaluated it is compared: this is how a worker that stalled
    // (SIGSTOP, swapping) and lost its tasks to others still checks them.
    if (!(envelope.has_result() && CompareOnly(Identity(identity), envelope.result(), batch))) {
      ++stats_.frames_dropped;
    }
    pb::Envelope e;
    e.mutable_error()->set_code(pb::UNKNOWN_WORKER);
    e.mutable_error()->set_message("say hello first");
    SendTo(identity, e);
    return;
  }
  Worker& worker = *it->second;
  worker.last_seen = Clock::now();
  switch (envelope.body_case()) {
    case pb::Envelope::kHeartbeat:
      break;
    case pb::Envelope::kResult:
      HandleResult(worker, envelope.result(), batch);
      break;
    case pb::Envelope::kError:
      HandleError(worker, envelope.error(), batch);
      break;
    case pb::Envelope::kBye: {
      for (uint64_t id : envelope.bye().returned_task_ids()) {
        if (worker.in_flight.erase(id)) Requeue(id, /*count_failure=*/false, "", batch);
      }
      DropWorker(identity, "left: " + envelope.bye().reason(), /*count_failure=*/true, batch);
      break;
    }
    default:
      ++stats_.frames_dropped;
      spdlog::warn("dropped an unexpected message from worker {}", worker.name);
  }
}

void ZmqDispatcher::HandleResult(Worker& worker, const pb::Result& result, Batch* batch) {
  const uint64_t id = result.task_id();
  if (id != proto::TaskId(result.generation(), result.individual())) {
    // Not a result of the task `id`: the worker still holds that task.
    ++stats_.results_rejected;
    spdlog::warn("rejected a result from {}: task id does not match its generation/individual",
                 worker.name);
    return;
  }
  // Only the worker that held the task can fail it: a peer sending results for
  // tasks it was never given must not use up the task's attempts.
  const bool held = worker.in_flight.erase(id) > 0;
  const auto it = batch ? batch->index.find(id) : std::map<uint64_t, size_t>::iterator();
  if (!batch || it == batch->index.end()) {
    // A late result of an earlier generation: compare it with the stored one.
    if (!CompareStored(worker.name, result)) {
      ++stats_.unknown_tasks;
      spdlog::warn("dropped a result from {} for unknown task (generation {}, individual {})",
                   worker.name, result.generation(), result.individual());
    }
    return;
  }
  const size_t pos = it->second;
  const EvalTask& task = (*batch->tasks)[pos];
  std::string why;
  if (!ValidResult(result, task, options_.config.robots(), &why)) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a result from {} (generation {}, individual {}): {}", worker.name,
                 task.generation, task.individual, why);
    if (held && !batch->done[pos]) {
      Requeue(id, /*count_failure=*/true, "invalid result: " + why, batch);
    }
    return;
  }
  pb::TrialMetricsList list;
  *list.mutable_trials() = result.trials();
  std::string bytes = list.SerializeAsString();
  if (batch->done[pos]) {
    CountDuplicate(worker.name, result, bytes == batch->accepted[pos], "accepted result");
    return;
  }
  // Accepted: remove it from every worker that still holds it (after a requeue).
  for (auto& [wid, w] : workers_) w->in_flight.erase(id);
  batch->queue.erase(std::remove(batch->queue.begin(), batch->queue.end(), pos),
                     batch->queue.end());
  batch->done[pos] = 1;
  batch->accepted[pos] = std::move(bytes);
  ++batch->done_count;
  ++stats_.results_accepted;
  EvalResult r;
  r.generation = task.generation;
  r.individual = task.individual;
  r.fitness = MeanDeliveries(list);
  r.trials = std::move(list);
  r.worker = worker.name;
  r.seconds = result.seconds();
  std::string sink_error;
  if (!(*batch->sink)(r, &sink_error)) {
    batch->failed = true;
    batch->error = sink_error;
    return;
  }
  if (options_.on_progress) {
    options_.on_progress(batch->done_count, static_cast<int>(batch->tasks->size()));
  }
}

bool ZmqDispatcher::CompareOnly(const std::string& who, const pb::Result& result,
                                const Batch* batch) {
  const uint64_t id = result.task_id();
  if (id != proto::TaskId(result.generation(), result.individual())) return false;
  const auto it = batch ? batch->index.find(id) : std::map<uint64_t, size_t>::const_iterator();
  if (!batch || it == batch->index.end()) return CompareStored(who, result);
  const size_t pos = it->second;
  if (!batch->done[pos]) return false;  // not evaluated yet: nothing to compare with
  std::string why;
  if (!ValidResult(result, (*batch->tasks)[pos], options_.config.robots(), &why)) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a result from unknown peer {} (generation {}, individual {}): {}", who,
                 result.generation(), result.individual(), why);
    return true;
  }
  CountDuplicate(who, result, TrialBytes(result) == batch->accepted[pos], "accepted result");
  return true;
}

bool ZmqDispatcher::CompareStored(const std::string& who, const pb::Result& result) {
  const std::string stored = options_.stored_trials
                                 ? options_.stored_trials(result.generation(), result.individual())
                                 : std::string();
  pb::TrialMetricsList stored_list;
  if (stored.empty() || !stored_list.ParseFromString(stored)) return false;
  // Checked as a result of the task its stored evaluation ran (same seeds).
  EvalTask as_stored;
  for (const pb::TrialMetrics& t : stored_list.trials()) as_stored.seeds.push_back(t.seed());
  std::string why;
  if (!ValidResult(result, as_stored, options_.config.robots(), &why)) {
    ++stats_.results_rejected;
    spdlog::warn("rejected a late result from {} (generation {}, individual {}): {}", who,
                 result.generation(), result.individual(), why);
    return true;
  }
  CountDuplicate(who, result, TrialBytes(result) == stored, "stored evaluation");
  return true;
}

void ZmqDispatcher::CountDuplicate(const std::string& who, const pb::Result& result, bool same,
                                   const char* against) {
  ++stats_.duplicates;
  if (same) return;
  ++stats_.determinism_errors;
  spdlog::error(
      "DETERMINISM ERROR: worker {} returned different trials for generation {} individual {} "
      "than the {}",
      who, result.generation(), result.individual(), against);
}

void ZmqDispatcher::HandleError(Worker& worker, const pb::Error& error, Batch* batch) {
  const uint64_t id = error.task_id();
  spdlog::warn("worker {} reports an error for task (generation {}, individual {}): {}",
               worker.name, proto::TaskGeneration(id), proto::TaskIndividual(id), error.message());
  if (worker.in_flight.erase(id)) Requeue(id, /*count_failure=*/true, error.message(), batch);
}

void ZmqDispatcher::Requeue(uint64_t task_id, bool count_failure, const std::string& why,
                            Batch* batch) {
  if (!batch || batch->failed) return;  // the first task to use up its attempts is named
  const auto it = batch->index.find(task_id);
  if (it == batch->index.end()) return;
  const size_t pos = it->second;
  if (batch->done[pos]) return;
  if (count_failure) {
    ++stats_.task_failures;
    ++batch->attempts[pos];
    if (!why.empty()) batch->last_error[pos] = why;
    if (batch->attempts[pos] >= options_.max_attempts) {
      const EvalTask& task = (*batch->tasks)[pos];
      batch->failed = true;
      batch->error =
          "task of generation " + std::to_string(task.generation) + ", individual " +
          std::to_string(task.individual) + " failed " + std::to_string(batch->attempts[pos]) +
          " times (last: " + batch->last_error[pos] + "); genome: " + GenomeText(task.genome);
      return;
    }
  }
  if (std::find(batch->queue.begin(), batch->queue.end(), pos) == batch->queue.end()) {
    batch->queue.push_front(pos);
  }
}

// A task on its last attempt is a suspect: it may be what kills workers. It
// is sent to a worker that holds nothing else, and that worker gets nothing
// more while it holds it, so that a task that crashes workers uses up its own
// attempts, not those of the tasks that happened to share a worker with it.
// Earlier retries run at full parallelism: a lost worker (preempted, say)
// makes all its tasks retries, and isolating them all would serialize them.
bool ZmqDispatcher::Suspect(const Batch& batch, size_t pos) const {
  return batch.attempts[pos] > 0 && batch.attempts[pos] >= options_.max_attempts - 1;
}

bool ZmqDispatcher::HoldsSuspect(const Worker& w, const Batch& batch) const {
  for (uint64_t id : w.in_flight) {
    const auto it = batch.index.find(id);
    if (it != batch.index.end() && Suspect(batch, it->second)) return true;
  }
  return false;
}

std::optional<size_t> ZmqDispatcher::NextTaskFor(const Worker& w, Batch* batch) {
  if (w.in_flight.empty()) {
    const size_t pos = batch->queue.front();
    batch->queue.pop_front();
    return pos;
  }
  if (HoldsSuspect(w, *batch)) return std::nullopt;
  for (auto it = batch->queue.begin(); it != batch->queue.end(); ++it) {
    if (Suspect(*batch, *it)) continue;
    const size_t pos = *it;
    batch->queue.erase(it);
    return pos;
  }
  return std::nullopt;
}

void ZmqDispatcher::Dispatch(Batch* batch) {
  bool sent = true;
  while (sent && !batch->queue.empty()) {
    sent = false;
    for (const std::string& identity : worker_order_) {
      if (batch->queue.empty()) break;
      auto it = workers_.find(identity);
      if (it == workers_.end()) continue;
      Worker& w = *it->second;
      if (static_cast<int>(w.in_flight.size()) >= w.capacity) continue;
      const std::optional<size_t> next = NextTaskFor(w, batch);
      if (!next) continue;
      const size_t pos = *next;
      const EvalTask& task = (*batch->tasks)[pos];
      const uint64_t id = proto::TaskId(task.generation, task.individual);
      pb::Envelope envelope;
      pb::Task* t = envelope.mutable_task();
      t->set_task_id(id);
      t->set_run_id(options_.run_id);
      t->set_generation(task.generation);
      t->set_individual(task.individual);
      *t->mutable_genome() = task.genome;
      for (uint64_t s : task.seeds) t->add_trial_seeds(s);
      *t->mutable_config() = options_.config;
      if (!SendTo(identity, envelope)) {
        batch->queue.push_front(pos);  // not sent: it stays first in line
        DropWorker(identity, "unreachable", /*count_failure=*/true, batch);
        sent = true;  // the worker list changed; look again
        break;
      }
      w.in_flight.insert(id);
      ++stats_.tasks_sent;
      sent = true;
    }
  }
}

void ZmqDispatcher::Heartbeats(Batch* batch) {
  if (Clock::now() - last_heartbeat_ < std::chrono::milliseconds(options_.heartbeat_ms)) return;
  last_heartbeat_ = Clock::now();
  std::vector<std::string> unreachable;
  for (const auto& [identity, w] : workers_) {
    pb::Envelope beat;
    beat.mutable_heartbeat();
    if (!SendTo(identity, beat)) unreachable.push_back(identity);
  }
  for (const std::string& identity : unreachable) {
    DropWorker(identity, "unreachable", /*count_failure=*/true, batch);
  }
}

void ZmqDispatcher::ReapSilent(Batch* batch) {
  const auto limit =
      std::chrono::milliseconds(static_cast<int64_t>(options_.liveness) * options_.heartbeat_ms);
  std::vector<std::string> dead;
  for (const auto& [identity, w] : workers_) {
    if (Clock::now() - w->last_seen > limit) dead.push_back(identity);
  }
  for (const std::string& identity : dead) {
    DropWorker(identity, "silent for " + std::to_string(limit.count()) + " ms",
               /*count_failure=*/true, batch);
  }
}

void ZmqDispatcher::DropWorker(const std::string& identity, const std::string& why,
                               bool count_failure, Batch* batch) {
  auto it = workers_.find(identity);
  if (it == workers_.end()) return;
  std::unique_ptr<Worker> w = std::move(it->second);
  workers_.erase(it);
  worker_order_.erase(std::remove(worker_order_.begin(), worker_order_.end(), identity),
                      worker_order_.end());
  ++stats_.workers_lost;
  spdlog::warn("worker {} {}; {} task(s) back in the queue; {} worker(s) left", w->name, why,
               w->in_flight.size(), workers_.size());
  for (uint64_t id : w->in_flight) {
    Requeue(id, count_failure, "worker " + w->name + " " + why, batch);
  }
}

void ZmqDispatcher::SayGoodbye(const std::string& reason) {
  for (const auto& [identity, w] : workers_) {
    pb::Envelope bye;
    bye.mutable_bye()->set_reason(reason);
    SendTo(identity, bye);
  }
}

}  // namespace forage::master
