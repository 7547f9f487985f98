// Starts and supervises forage-worker processes on this machine (the
// `--local-workers N` default): each is started with --connect ENDPOINT and a
// share of the cores, restarted if it dies while the run goes on (at most
// `max_restarts` times in all), and stopped with SIGTERM (then SIGKILL) when
// the pool is destroyed. Their output (stdout and stderr) is appended to a log
// file, never written to the master's terminal, where it would garble the bar.
#ifndef FORAGE_MASTER_DISPATCH_LOCAL_WORKERS_H_
#define FORAGE_MASTER_DISPATCH_LOCAL_WORKERS_H_

#include <sys/types.h>

#include <string>
#include <vector>

namespace forage::master {

// A forage binary the master runs: $`env` if set, else `name` beside the
// running forage-master. Empty when neither exists.
std::string FindBinaryBeside(const char* name, const char* env);

// FindBinaryBeside("forage-worker", "FORAGE_WORKER").
std::string FindWorkerBinary();

// The build id `binary` reports with --version (its "forage-worker BUILD"
// line). False with *error when it does not answer so within 10 s.
[[nodiscard]] bool WorkerBuild(const std::string& binary, std::string* build, std::string* error);

class LocalWorkers {
 public:
  // `log_path`: the file the workers' output is appended to ("" = inherit the
  // master's stdout and stderr). `keys_dir`: given to each worker as --keys
  // ("" = a plain connection).
  LocalWorkers(std::string binary, std::string endpoint, int count, int threads_each,
               std::string log_path, std::string keys_dir, int max_restarts = 20);
  ~LocalWorkers();
  LocalWorkers(const LocalWorkers&) = delete;
  LocalWorkers& operator=(const LocalWorkers&) = delete;

  // Starts the processes. False with *error when one cannot be started, or
  // the binary is not a forage-worker of this master's build.
  [[nodiscard]] bool Start(std::string* error);
  // Reaps exited workers and restarts them; call regularly.
  void Supervise();
  // SIGTERM to all, wait up to 3 s, then SIGKILL.
  void StopAll();
  const std::vector<pid_t>& pids() const { return pids_; }
  // True when no worker is running and none will be restarted (the restart
  // limit is used up, or a restart failed): the pool will never serve again.
  [[nodiscard]] bool Exhausted() const;
  int max_restarts() const { return max_restarts_; }

 private:
  pid_t Spawn(int index, std::string* error);

  std::string binary_, endpoint_;
  std::string log_path_;
  std::string keys_dir_;  // the workers' output, appended; "" = inherited
  int count_, threads_each_, max_restarts_, restarts_left_;
  std::vector<pid_t> pids_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_LOCAL_WORKERS_H_
