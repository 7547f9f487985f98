// forage-worker: serves a master over ZeroMQ (DEALER to the master's ROUTER).
//
// The I/O thread (the caller of RunWorker) says hello, heartbeats every second
// whether or not trials are running, validates each task, hands its trials to
// a TrialExecutor and sends each result as it completes. A malformed task gets
// an error reply and the worker keeps serving. A master silent for 3 heartbeats
// is presumed gone: the worker drops its tasks and reconnects with back-off
// (1 s doubling to 32 s). A refusal (other protocol or build) is printed and
// ends the worker with exit code 1. SIGTERM / SIGINT hand the unfinished tasks
// back (Bye) and end it with exit code 0.
#ifndef FORAGE_WORKER_SERVICE_WORKER_SERVICE_H_
#define FORAGE_WORKER_SERVICE_WORKER_SERVICE_H_

#include <string>

namespace forage::worker {

struct WorkerOptions {
  std::string endpoint;  // e.g. tcp://127.0.0.1:5555
  int threads = 0;       // 0 = all cores
  int heartbeat_ms = 1000;
  int liveness = 3;
  int reconnect_initial_ms = 1000;
  int reconnect_max_ms = 32000;
  bool exit_when_master_leaves = false;  // exit 0 on the master's Bye instead of waiting
  std::string name;                      // shown in the master's logs; default host:pid
  int task_delay_ms = 0;  // testing aid: hold each result this long before sending it
  // CURVE (empty public keys: a plain connection): the master's public key and
  // this worker's pair, in Z85.
  std::string server_public_key;
  std::string public_key, secret_key;
};

// Serves until a signal or a refusal; returns the process exit code.
int RunWorker(const WorkerOptions& options);

// forage-worker's command line.
int ForageWorkerMain(int argc, char** argv);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_SERVICE_WORKER_SERVICE_H_
