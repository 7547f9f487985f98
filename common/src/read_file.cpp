#include "forage/common/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

namespace forage {

namespace {

std::string Reason(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

bool ReadInputFile(const std::string& path, std::string* text, std::string* error,
                   size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the fstat below
  // then refuses it.
  const Fd file{open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (file.fd < 0) {
    *error = Reason("cannot open");
    return false;
  }
  struct stat st {};
  if (fstat(file.fd, &st) != 0) {
    *error = Reason("cannot stat");
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    *error = "is a directory, not a file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = "is not a regular file (a device, FIFO or socket)";
    return false;
  }
  const std::string limit = std::to_string(max_bytes >> 20) + " MiB";
  if (static_cast<size_t>(st.st_size) > max_bytes) {
    *error = "is larger than " + limit;
    return false;
  }
  std::string out;
  out.resize(static_cast<size_t>(st.st_size));
  size_t done = 0;
  for (;;) {
    if (done == out.size()) {
      // The file may have grown since fstat: read on, within the cap.
      if (out.size() >= max_bytes) {
        char probe;
        const ssize_t more = read(file.fd, &probe, 1);
        if (more > 0) {
          *error = "is larger than " + limit;
          return false;
        }
        break;
      }
      out.resize(std::min(max_bytes, std::max<size_t>(out.size() * 2, 4096)));
    }
    const ssize_t n = read(file.fd, out.data() + done, out.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = Reason("cannot read");
      return false;
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  out.resize(done);
  *text = std::move(out);
  return true;
}

}  // namespace forage
