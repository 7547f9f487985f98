#include "forage/master/dispatch/local_workers.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "forage/proto/protocol.h"

namespace forage::master {

std::string FindBinaryBeside(const char* name, const char* env) {
  if (const char* given = std::getenv(env); given && *given) return given;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const std::filesystem::path beside = self.parent_path() / name;
  return std::filesystem::exists(beside) ? beside.string() : "";
}

std::string FindWorkerBinary() { return FindBinaryBeside("forage-worker", "FORAGE_WORKER"); }

bool WorkerBuild(const std::string& binary, std::string* build, std::string* error) {
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    return false;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    close(out[0]);
    close(out[1]);
    return false;
  }
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null >= 0) dup2(null, STDERR_FILENO);
    const char* argv[] = {binary.c_str(), "--version", nullptr};
    execv(binary.c_str(), const_cast<char* const*>(argv));
    _exit(127);
  }
  close(out[1]);
  // A worker answers --version at once; one that does not within 10 s is
  // not a forage-worker this master can use.
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{out[0], POLLIN, 0};
    if (left.count() <= 0 || poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    char chunk[256];
    const ssize_t n = read(out[0], chunk, sizeof chunk);
    if (n <= 0 || text.size() > 4096) break;
    text.append(chunk, static_cast<size_t>(n));
  }
  close(out[0]);
  int status = 0;
  if (waitpid(pid, &status, WNOHANG) != pid) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  // "forage-worker BUILD\n"
  const std::string prefix = "forage-worker ";
  const size_t end = text.find('\n');
  if (text.rfind(prefix, 0) != 0 || end == std::string::npos || end <= prefix.size()) {
    *error = binary + " --version did not answer as a forage-worker does (\"forage-worker BUILD\")";
    return false;
  }
  *build = text.substr(prefix.size(), end - prefix.size());
  return true;
}

LocalWorkers::LocalWorkers(std::string binary, std::string endpoint, int count, int threads_each,
                           std::string log_path, std::string keys_dir, int max_restarts)
    : binary_(std::move(binary)),
      endpoint_(std::move(endpoint)),
      log_path_(std::move(log_path)),
      keys_dir_(std::move(keys_dir)),
      count_(count),
      threads_each_(threads_each),
      max_restarts_(max_restarts),
      restarts_left_(max_restarts) {}

LocalWorkers::~LocalWorkers() { StopAll(); }

pid_t LocalWorkers::Spawn(int index, std::string* error) {
  const std::string threads = std::to_string(threads_each_);
  const std::string name = "local-" + std::to_string(index);
  // Built before fork: the child of a threaded process may only exec.
  std::vector<const char*> argv = {binary_.c_str(), "--connect",       endpoint_.c_str(),
                                   "--threads",     threads.c_str(),   "--name",
                                   name.c_str(),    "--exit-when-done"};
  if (!keys_dir_.empty()) argv.insert(argv.end(), {"--keys", keys_dir_.c_str()});
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    return -1;
  }
  if (pid == 0) {
    // A local worker must not outlive its master, even one killed with SIGKILL.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(0);
    if (!log_path_.empty()) {
      const int log = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (log >= 0) {
        dup2(log, STDOUT_FILENO);
        dup2(log, STDERR_FILENO);
      }
    }
    execv(binary_.c_str(), const_cast<char* const*>(argv.data()));
    std::fprintf(stderr, "forage-master: cannot start %s: %s\n", binary_.c_str(),
                 std::strerror(errno));
    _exit(127);
  }
  return pid;
}

bool LocalWorkers::Start(std::string* error) {
  if (binary_.empty()) {
    *error = "cannot find forage-worker (set FORAGE_WORKER or keep it beside forage-master)";
    return false;
  }
  // A worker of another build would be refused at its hello, restarted, and
  // refused again until the restarts ran out: say so before starting any.
  std::string build;
  if (!WorkerBuild(binary_, &build, error)) return false;
  if (build != proto::BuildId()) {
    *error = binary_ + " is build " + build + " and this forage-master is build " +
             proto::BuildId() +
             ": the master would refuse it (rebuild both, or set FORAGE_WORKER to the "
             "forage-worker of this build)";
    return false;
  }
  for (int i = 0; i < count_; ++i) {
    const pid_t pid = Spawn(i, error);
    if (pid < 0) return false;
    pids_.push_back(pid);
  }
  spdlog::info("started {} local worker(s) with {} thread(s) each", count_, threads_each_);
  return true;
}

void LocalWorkers::Supervise() {
  for (size_t i = 0; i < pids_.size(); ++i) {
    if (pids_[i] <= 0) continue;
    int status = 0;
    const pid_t r = waitpid(pids_[i], &status, WNOHANG);
    if (r != pids_[i]) continue;
    const std::string how = WIFSIGNALED(status)
                                ? "was killed by signal " + std::to_string(WTERMSIG(status))
                                : "exited with " + std::to_string(WEXITSTATUS(status));
    if (restarts_left_ <= 0) {
      spdlog::warn("local worker {} {}; no restarts left", pids_[i], how);
      pids_[i] = -1;
      continue;
    }
    --restarts_left_;
    std::string error;
    const pid_t pid = Spawn(static_cast<int>(i), &error);
    if (pid < 0) {
      spdlog::warn("local worker {} {}; cannot restart it: {}", pids_[i], how, error);
    } else {
      spdlog::warn("local worker {} {}; restarted as {}", pids_[i], how, pid);
    }
    pids_[i] = pid;
  }
}

bool LocalWorkers::Exhausted() const {
  // A slot is emptied (-1) only when its worker died with no restart left or
  // could not be restarted; empty slots are never refilled.
  for (pid_t pid : pids_) {
    if (pid > 0) return false;
  }
  return true;
}

void LocalWorkers::StopAll() {
  for (pid_t pid : pids_) {
    if (pid > 0) kill(pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  for (pid_t& pid : pids_) {
    while (pid > 0) {
      if (waitpid(pid, nullptr, WNOHANG) == pid) {
        pid = -1;
      } else if (std::chrono::steady_clock::now() > deadline) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
        pid = -1;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
}

}  // namespace forage::master
