// An exclusive lock on a run directory, held by the master that evolves it.
//
// flock(2) on RUN_DIR/lock, which also records the holder ("pid PID on HOST
// since TIME"), so that a second `evolve`/`resume` of the same directory is
// refused with the holder named. The kernel releases the lock when the
// holder exits, however it exits (kill -9 included); the file stays, and a
// stale record in it means nothing. Readers (`status`, `export`, `verify`)
// take no lock; `status --follow` only tests it (Held).
#ifndef FORAGE_MASTER_STORE_RUN_LOCK_H_
#define FORAGE_MASTER_STORE_RUN_LOCK_H_

#include <memory>
#include <string>

namespace forage::master {

class RunDirLock {
 public:
  // Locks DIR (which must exist). Null with *error naming the holder when
  // another process holds it, or the problem when the file cannot be made.
  [[nodiscard]] static std::unique_ptr<RunDirLock> Acquire(const std::string& dir,
                                                           std::string* error);
  // Whether a master holds DIR's lock now (for `status --follow`, which stops
  // following a run that no master is running). Takes no lock that lasts.
  static bool Held(const std::string& dir);
  ~RunDirLock();  // releases the lock
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  explicit RunDirLock(int fd) : fd_(fd) {}
  int fd_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_STORE_RUN_LOCK_H_
