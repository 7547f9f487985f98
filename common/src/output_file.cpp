#include "forage/common/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace forage {

namespace {

namespace fs = std::filesystem;

// The directory a file path lies in ("." for a bare name).
fs::path DirectoryOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

bool SameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

// Whether `path` is, or lies directly in, the protected `guarded` (a file or
// a directory).
bool Guarded(const std::string& path, const std::string& guarded) {
  std::error_code ec;
  if (fs::is_directory(guarded, ec)) return SameFile(DirectoryOf(path), guarded);
  return SameFile(path, guarded);
}

// Creates a new temporary file beside `path` (mode 0666 less the umask, as
// any new output), named *tmp; -1 with errno set on failure.
int CreateBeside(const std::string& path, std::string* tmp) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    *tmp = path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
    const int fd = open(tmp->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

}  // namespace

bool CheckOutputPath(const std::string& path, const std::vector<std::string>& protected_paths,
                     std::string* error) {
  std::error_code ec;
  if (path.empty()) {
    *error = "the output path is empty";
    return false;
  }
  if (fs::is_directory(path, ec)) {
    *error = path + " is a directory; give a file name";
    return false;
  }
  const fs::path dir = DirectoryOf(path);
  if (!fs::is_directory(dir, ec)) {
    *error = path + ": directory " + dir.string() + " does not exist";
    return false;
  }
  if (access(dir.c_str(), W_OK | X_OK) != 0) {
    *error = path + ": cannot write in " + dir.string() + ": " + std::strerror(errno);
    return false;
  }
  for (const std::string& guarded : protected_paths) {
    if (Guarded(path, guarded)) {
      *error = path + (fs::is_directory(guarded, ec) ? " would write into " : " would replace ") +
               guarded + ", which this command reads or a run keeps";
      return false;
    }
  }
  return true;
}

bool WriteOutputFile(const std::string& path, std::string_view text, std::string* error) {
  std::string tmp;
  const int fd = CreateBeside(path, &tmp);
  if (fd < 0) {
    *error = path + ": cannot create a temporary file beside it: " + std::strerror(errno);
    return false;
  }
  const auto fail = [&](const char* what) {
    *error = path + ": " + what + ": " + std::strerror(errno);
    close(fd);
    unlink(tmp.c_str());
    return false;
  };
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write");
    }
    done += static_cast<size_t>(n);
  }
  if (close(fd) != 0) {
    *error = path + ": cannot write: " + std::strerror(errno);
    unlink(tmp.c_str());
    return false;
  }
  if (rename(tmp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot write: " + std::strerror(errno);
    unlink(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace forage
