#include "forage/worker/reports/picture_file.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "forage/common/output_file.h"

extern char** environ;

namespace forage::worker {

namespace {

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Runs rsvg-convert on `svg_path` into `out_path`, a temporary file for the
// picture `path`; false with *error, which names `path`.
bool Convert(const std::string& format, const std::string& svg_path, const std::string& out_path,
             const std::string& path, std::string* error) {
  std::vector<std::string> args = {"rsvg-convert", "--format", format, "--output", out_path};
  if (format == "png") args.insert(args.end(), {"--zoom", "2"});
  args.push_back(svg_path);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "rsvg-convert", nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) {
    *error = std::string("cannot run rsvg-convert (Debian's librsvg2-bin) to write a ") + format +
             ": " + std::strerror(spawned) + "; write an .svg instead";
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *error = path + ": rsvg-convert could not convert the picture to " + format;
    return false;
  }
  return true;
}

}  // namespace

bool PictureConverterFound(const std::string& path, std::string* error) {
  if (Extension(path) == ".svg") return true;
  const char* search = std::getenv("PATH");
  std::string dirs = search ? search : "";
  for (size_t start = 0; start <= dirs.size();) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/rsvg-convert";
    if (access(candidate.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  *error = path + ": writing a " + Extension(path).substr(1) +
           " needs rsvg-convert (Debian's librsvg2-bin), which is not on PATH; install it, or "
           "write an .svg";
  return false;
}

bool IsPictureFormat(const std::string& path) {
  const std::string ext = Extension(path);
  return ext == ".svg" || ext == ".png" || ext == ".pdf";
}

bool WritePicture(const std::string& svg, const std::string& path, std::string* error) {
  const std::string ext = Extension(path);
  if (!IsPictureFormat(path)) {
    *error = path + ": a picture must be .svg, .png or .pdf";
    return false;
  }
  if (ext == ".svg") return WriteOutputFile(path, svg, error);
  const std::string tmp_svg = path + ".tmp.svg";
  const std::string tmp_out = path + ".tmp" + ext;
  bool ok =
      WriteOutputFile(tmp_svg, svg, error) && Convert(ext.substr(1), tmp_svg, tmp_out, path, error);
  std::error_code ec;
  std::filesystem::remove(tmp_svg, ec);
  if (ok) {
    std::filesystem::rename(tmp_out, path, ec);
    if (ec) {
      *error = path + ": cannot write: " + ec.message();
      ok = false;
    }
  }
  if (!ok) std::filesystem::remove(tmp_out, ec);
  return ok;
}

}  // namespace forage::worker
