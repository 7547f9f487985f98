// Helpers for tests that run real processes (forage-master, forage-worker):
// unique temporary directories, child processes that never outlive their test,
// waiting with generous timeouts (only to avoid hangs; nothing here measures
// time), and small file utilities.
//
// Every child is started in its own process group with PR_SET_PDEATHSIG, and
// a Process that goes out of scope while its child runs kills the whole group
// with SIGKILL and reaps it. So a failing REQUIRE, an exception or a crash of
// the test binary leaves no master, worker or local worker behind.
//
// Single-threaded use (one test's thread); children are started with fork +
// execv, and between the two only async-signal-safe calls are made, so a test
// may start processes while it has ZeroMQ threads running.
#ifndef FORAGE_TESTS_COMMON_PROCESS_UTIL_H_
#define FORAGE_TESTS_COMMON_PROCESS_UTIL_H_

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace forage::testing {

using namespace std::chrono_literals;

// Hang guards: generous, never part of what a test asserts.
inline constexpr std::chrono::milliseconds kProcessTimeout = 90s;
inline constexpr std::chrono::milliseconds kShortTimeout = 30s;

inline std::string BinaryPath(const std::string& name) {
  return std::string(FORAGE_BINARY_DIR) + "/bin/" + name;
}
inline std::string SourcePath(const std::string& relative) {
  return std::string(FORAGE_SOURCE_DIR) + "/" + relative;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string();
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The parts of `s` between `sep`s; a trailing separator adds no empty part
// (so the lines of a text that ends with '\n').
inline std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

inline bool FileExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path);
}

// Calls `done` every `poll` until it returns true (then true) or `timeout`
// passes (then false).
inline bool WaitFor(const std::function<bool()>& done,
                    std::chrono::milliseconds timeout = kProcessTimeout,
                    std::chrono::milliseconds poll = 5ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(poll);
  }
}

// A fresh directory /tmp/forage-test-TAG-XXXXXX, removed with everything in it
// when the object goes (kept when FORAGE_KEEP_TEST_DIRS is set, for debugging).
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::string pattern = "/tmp/forage-test-" + tag + "-XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) {
      throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    }
    path_ = buf.data();
  }
  ~TempDir() {
    if (std::getenv("FORAGE_KEEP_TEST_DIRS")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // A path inside the directory (not created).
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct ExitStatus {
  bool exited = false;  // by exit(); else killed by `signal`
  int code = -1;
  int signal = 0;

  bool ok() const { return exited && code == 0; }
  std::string ToString() const {
    return exited ? "exit code " + std::to_string(code)
                  : "killed by signal " + std::to_string(signal);
  }
  static ExitStatus FromWait(int status) {
    ExitStatus s;
    if (WIFEXITED(status)) {
      s.exited = true;
      s.code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      s.signal = WTERMSIG(status);
    }
    return s;
  }
};

// One child process: argv[0] is the executable's path. Its stdout and stderr
// go to `log_prefix`.out and `log_prefix`.err.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log_prefix)
      : out_path_(log_prefix + ".out"), err_path_(log_prefix + ".err") {
    if (argv.empty()) throw std::invalid_argument("Process: empty argv");
    for (const std::string& a : argv) command_ += (command_.empty() ? "" : " ") + a;
    // Everything the child needs is prepared before fork.
    std::vector<std::string> args = argv;
    std::vector<char*> cargs;
    for (std::string& a : args) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out < 0 || err < 0) {
      if (out >= 0) close(out);
      if (err >= 0) close(err);
      throw std::runtime_error("cannot open the logs " + log_prefix + ".*");
    }
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) {
      close(out);
      close(err);
      throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid_ == 0) {
      setpgid(0, 0);  // its own group, so that a kill reaches its children too
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(126);
      dup2(out, STDOUT_FILENO);
      dup2(err, STDERR_FILENO);
      const int null = open("/dev/null", O_RDONLY);
      if (null >= 0) dup2(null, STDIN_FILENO);
      execv(cargs[0], cargs.data());
      static const char msg[] = "process_util: execv failed\n";
      ssize_t ignored = write(STDERR_FILENO, msg, sizeof msg - 1);
      (void)ignored;
      _exit(127);
    }
    setpgid(pid_, pid_);  // also from the parent, against the race with the child
    close(out);
    close(err);
  }

  ~Process() {
    if (pid_ > 0 && !status_) {
      // The group first (its leader, unreaped, keeps the group id reserved):
      // whatever the child started (e.g. local workers) goes too.
      kill(-pid_, SIGKILL);
      kill(pid_, SIGKILL);
      int status = 0;
      while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& command() const { return command_; }

  // True while the child has not exited (reaps it when it has).
  bool Running() {
    if (status_) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      status_ = ExitStatus::FromWait(status);
      return false;
    }
    return true;
  }

  // Waits for the child to exit; nullopt after `timeout` (the child runs on).
  std::optional<ExitStatus> Wait(std::chrono::milliseconds timeout = kProcessTimeout) {
    if (!WaitFor([this] { return !Running(); }, timeout, 5ms)) return std::nullopt;
    return status_;
  }

  // Sends `sig` to the child only (not its group).
  void Signal(int sig) {
    if (!status_) kill(pid_, sig);
  }

  // SIGKILL to the child only, and reaps it.
  ExitStatus KillNow() {
    Signal(SIGKILL);
    int status = 0;
    if (!status_) {
      while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      status_ = ExitStatus::FromWait(status);
    }
    return *status_;
  }

  std::string Stdout() const { return ReadFile(out_path_); }
  std::string Stderr() const { return ReadFile(err_path_); }
  // Both streams, for searching logs (spdlog writes to stdout, errors go to stderr).
  std::string Output() const {
    return "--- " + command_ + "\n--- stdout:\n" + Stdout() + "--- stderr:\n" + Stderr();
  }

 private:
  pid_t pid_ = -1;
  std::string command_;
  std::string out_path_, err_path_;
  std::optional<ExitStatus> status_;
};

struct RunOutput {
  std::optional<ExitStatus> status;  // nullopt: it hung and was killed
  std::string out, err;
  std::string command;
  int code() const { return status && status->exited ? status->code : -1; }
  std::string Describe() const {
    return "--- " + command + " -> " + (status ? status->ToString() : "timed out") +
           "\n--- stdout:\n" + out + "--- stderr:\n" + err;
  }
};

// Runs a command to its end (killed after `timeout`) and returns what it printed.
inline RunOutput RunCommand(const std::vector<std::string>& argv, const std::string& log_prefix,
                            std::chrono::milliseconds timeout = kProcessTimeout) {
  Process p(argv, log_prefix);
  RunOutput r;
  r.command = p.command();
  r.status = p.Wait(timeout);
  if (!r.status) p.KillNow();
  r.out = p.Stdout();
  r.err = p.Stderr();
  return r;
}

// Number of non-overlapping occurrences of `needle` in `haystack`.
inline int CountOccurrences(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (size_t pos = haystack.find(needle); pos != std::string::npos;
       pos = haystack.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_COMMON_PROCESS_UTIL_H_
