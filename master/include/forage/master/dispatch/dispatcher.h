// The ZeroMQ evaluator: a ROUTER socket that workers (DEALER) connect to.
//
// A thin shell around the TaskBook (task_book.h), which holds the policy:
// this class reads frames, checks the protocol version and the build id of a
// hello, turns every message into a call on the book, and sends the tasks,
// welcomes, refusals and heartbeats (every heartbeat_ms, both ways). A frame
// that does not parse or validate is dropped, logged and counted, never a
// crash. The protocol is in proto/PROTOCOL.md.
//
// Single-threaded: all calls from one thread (the master's main loop).
#ifndef FORAGE_MASTER_DISPATCH_DISPATCHER_H_
#define FORAGE_MASTER_DISPATCH_DISPATCHER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "forage/master/dispatch/evaluator.h"
#include "forage/master/dispatch/task_book.h"

namespace forage::master {

// CURVE on the ROUTER: the master's secret key and the workers' public keys
// (Z85) its ZAP handler admits; a peer with any other key fails the
// handshake and never reaches the dispatcher.
struct CurveServer {
  std::string public_key, secret_key;
  std::set<std::string> authorized;
};

struct DispatcherOptions {
  std::string bind = "tcp://127.0.0.1:*";  // "*" port = any free port
  std::string run_id;
  std::string build_id;
  pb::ExperimentConfig config;  // sent with every task
  int heartbeat_ms = 1000;
  int64_t max_message_bytes = 64ll << 20;
  // Attempts, deadlines, quarantine and caps (the robot count is taken from
  // `config`, the liveness limit is 3 heartbeats unless set).
  TaskBookOptions book;
  // Called on every turn of the event loop (at least every 100 ms).
  std::function<void()> on_turn;
  // Polled on every turn; true ends the batch with an "interrupted" error.
  std::function<bool()> interrupted;
  // Polled on every turn with the number of live workers and the book's
  // Stalled() description; a non-empty answer ends the batch with that error
  // (the run cannot go on: no worker that could help is left or will come).
  std::function<std::string(int live_workers, const std::string& stalled)> hopeless;
  // Called after each newly accepted result: (done, total) of the batch.
  std::function<void(int, int)> on_progress;
  // The stored evaluations of earlier generations, for late results.
  StoredLookup stored;
  // Authentication and encryption; none: a plain, unauthenticated socket.
  std::optional<CurveServer> curve;
};

class ZmqDispatcher : public Evaluator {
 public:
  explicit ZmqDispatcher(DispatcherOptions options);
  ~ZmqDispatcher() override;

  // Binds the ROUTER socket. False with *error when the endpoint is unusable.
  [[nodiscard]] bool Start(std::string* error);
  // The bound endpoint with its real port (after Start).
  const std::string& endpoint() const { return endpoint_; }

  [[nodiscard]] bool Evaluate(const std::vector<EvalTask>& tasks, const ResultSink& sink,
                              std::string* error) override;
  // Serves until every open dispute (a late result that disagreed with a
  // stored evaluation) is decided. False with *error when one cannot be.
  [[nodiscard]] bool Settle(std::string* error);

  // Serves hellos and heartbeats for `ms` without a batch (e.g. while waiting
  // for the first worker).
  void Idle(int ms);
  // Tells every worker the run is over.
  void SayGoodbye(const std::string& reason);

  int live_workers() const { return book_.live_workers(); }
  int live_threads() const { return book_.live_threads(); }
  const DispatcherStats& stats() const { return book_.stats(); }

 private:
  void Turn(int timeout_ms);
  // Answers one ZAP request (RFC 27): admits the authorized CURVE keys.
  void Authenticate();
  void ReadAll();
  void HandleFrame(const std::string& identity, const std::string& payload);
  void HandleHello(const std::string& identity, const pb::Hello& hello);
  void Refuse(const std::string& identity, pb::ErrorCode code, const std::string& message);
  void Dispatch();
  void Heartbeats();
  enum class Sent { kYes, kBusy, kGone };  // kBusy: the peer's queue is full now
  // Best effort where the result is ignored (a refusal, a goodbye).
  Sent SendTo(const std::string& identity, const pb::Envelope& envelope);

  DispatcherOptions options_;
  TaskBook book_;
  zmq::context_t ctx_;
  std::unique_ptr<zmq::socket_t> zap_;  // the ZAP handler (with CURVE only)
  std::unique_ptr<zmq::socket_t> socket_;
  std::string endpoint_;
  SteadyTime last_heartbeat_;
  int zap_refusals_logged_ = 0;
  bool closing_ = false;  // goodbyes said: late results are no longer looked at
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_DISPATCHER_H_
