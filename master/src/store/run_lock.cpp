#include "forage/master/store/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "forage/common/utc_time.h"

namespace forage::master {

namespace {

std::string Holder(int fd) {
  char buf[256] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string text = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text.empty() ? "another process" : text;
}

std::string Record() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
  return "pid " + std::to_string(getpid()) + " on " + host + " since " + NowUtc() + "\n";
}

}  // namespace

std::unique_ptr<RunDirLock> RunDirLock::Acquire(const std::string& dir, std::string* error) {
  const std::string path = (std::filesystem::path(dir) / "lock").string();
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = "cannot open " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  // `status` probes the lock with a shared one for an instant (RunDirLock::
  // Held): a master starting just then tries again for up to 200 ms before
  // calling the directory in use.
  int locked = flock(fd, LOCK_EX | LOCK_NB);
  for (int retry = 0; locked != 0 && errno == EWOULDBLOCK && retry < 20; ++retry) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    locked = flock(fd, LOCK_EX | LOCK_NB);
  }
  if (locked != 0) {
    const int e = errno;
    *error = e == EWOULDBLOCK ? dir + " is in use by another forage-master (" + Holder(fd) +
                                    "); wait for it to finish or stop it first"
                              : "cannot lock " + path + ": " + std::strerror(e);
    close(fd);
    return nullptr;
  }
  const std::string record = Record();
  if (ftruncate(fd, 0) != 0 ||
      pwrite(fd, record.data(), record.size(), 0) != static_cast<ssize_t>(record.size())) {
    // The lock holds all the same; only the holder's name is missing.
  }
  return std::unique_ptr<RunDirLock>(new RunDirLock(fd));
}

bool RunDirLock::Held(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "lock").string();
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // no lock file: no master has ever run here
  // A shared lock is refused while a master holds its exclusive one.
  const bool held = flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  close(fd);  // releases the shared lock, if it was granted
  return held;
}

RunDirLock::~RunDirLock() { close(fd_); }

}  // namespace forage::master
