#include "forage/worker/reports/video_file.h"

#include <cairo.h>
#include <librsvg/rsvg.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <vector>

#include "forage/worker/reports/svg_render.h"

extern char** environ;

namespace forage::worker {

namespace {

std::string Extension(const std::string& path) {
  return std::filesystem::path(path).extension().string();
}

// The picture of `svg` as ARGB32 pixels on a white `width` x `height`
// surface; false with *error when librsvg cannot read it.
bool Rasterise(const std::string& svg, cairo_surface_t* surface, std::string* error) {
  GError* why = nullptr;
  RsvgHandle* handle =
      rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &why);
  if (handle == nullptr) {
    *error = std::string("librsvg cannot read a frame: ") + (why ? why->message : "?");
    if (why) g_error_free(why);
    return false;
  }
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const RsvgRectangle viewport = {0, 0, static_cast<double>(cairo_image_surface_get_width(surface)),
                                  static_cast<double>(cairo_image_surface_get_height(surface))};
  const bool ok = rsvg_handle_render_document(handle, cr, &viewport, &why);
  cairo_destroy(cr);
  g_object_unref(handle);
  if (!ok) {
    *error = std::string("librsvg cannot draw a frame: ") + (why ? why->message : "?");
    if (why) g_error_free(why);
  }
  cairo_surface_flush(surface);
  return ok;
}

// ffmpeg reading raw BGRA frames of width x height on its stdin.
class Encoder {
 public:
  bool Start(int width, int height, double fps, const std::string& out, bool gif,
             std::string* error) {
    int fds[2];
    if (pipe(fds) != 0) {
      *error = std::string("pipe: ") + std::strerror(errno);
      return false;
    }
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    std::vector<std::string> args = {"ffmpeg", "-hide_banner", "-loglevel",         "error", "-y",
                                     "-f",     "rawvideo",     "-pix_fmt",          "bgra",  "-s",
                                     size,     "-r",           std::to_string(fps), "-i",    "-"};
    if (gif) {
      args.insert(
          args.end(),
          {"-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse", "-f", "gif"});
    } else {
      args.insert(args.end(), {"-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "23", "-movflags",
                               "+faststart", "-f", "mp4"});
    }
    args.push_back(out);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int spawned = posix_spawnp(&pid_, "ffmpeg", &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[0]);
    if (spawned != 0) {
      close(fds[1]);
      *error = std::string("cannot run ffmpeg (Debian's ffmpeg package) to write a video: ") +
               std::strerror(spawned) + "; write an .html replay instead";
      return false;
    }
    fd_ = fds[1];
    return true;
  }

  bool Write(const unsigned char* data, size_t size, std::string* error) {
    for (size_t done = 0; done < size;) {
      const ssize_t n = write(fd_, data + done, size - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        *error = "ffmpeg stopped reading frames (see its message above)";
        return false;
      }
      done += static_cast<size_t>(n);
    }
    return true;
  }

  // Closes its input and waits; false when ffmpeg failed.
  bool Finish(std::string* error) {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      *error = "ffmpeg could not encode the video (see its message above)";
      return false;
    }
    return true;
  }

 private:
  pid_t pid_ = 0;
  int fd_ = -1;
};

}  // namespace

bool IsVideoPath(const std::string& path) {
  const std::string ext = Extension(path);
  return ext == ".mp4" || ext == ".gif";
}

bool WriteVideo(const sim::Trajectory& trajectory, const VideoOptions& options,
                const std::string& path, std::string* error) {
  if (trajectory.frame_count() == 0) {
    *error = "the trajectory has no frame";
    return false;
  }
  // The picture's size, rounded up to even numbers as H.264 wants.
  const std::string first = DrawArenaSvg(TrajectoryScene(trajectory, 0, options.title));
  GError* why = nullptr;
  RsvgHandle* probe =
      rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(first.data()), first.size(), &why);
  if (probe == nullptr) {
    *error = std::string("librsvg cannot read a frame: ") + (why ? why->message : "?");
    if (why) g_error_free(why);
    return false;
  }
  gdouble w = 0, h = 0;
  rsvg_handle_get_intrinsic_size_in_pixels(probe, &w, &h);
  g_object_unref(probe);
  const int width = (static_cast<int>(std::ceil(w)) + 1) / 2 * 2;
  const int height = (static_cast<int>(std::ceil(h)) + 1) / 2 * 2;

  const bool gif = Extension(path) == ".gif";
  const std::string tmp = path + ".tmp" + Extension(path);
  // A broken pipe is an error to report, not a signal that ends forage-sim.
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old);
  Encoder encoder;
  bool ok = encoder.Start(width, height, options.frames_per_second, tmp, gif, error);
  if (ok) {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    const int stride = cairo_image_surface_get_stride(surface);
    std::vector<unsigned char> row_major(static_cast<size_t>(width) * 4 * height);
    for (int64_t f = 0; ok && f < trajectory.frame_count(); ++f) {
      ok = Rasterise(DrawArenaSvg(TrajectoryScene(trajectory, f, options.title)), surface, error);
      const unsigned char* data = cairo_image_surface_get_data(surface);
      for (int y = 0; ok && y < height; ++y) {  // without the surface's row padding
        std::memcpy(row_major.data() + static_cast<size_t>(y) * width * 4,
                    data + static_cast<size_t>(y) * stride, static_cast<size_t>(width) * 4);
      }
      ok = ok && encoder.Write(row_major.data(), row_major.size(), error);
    }
    cairo_surface_destroy(surface);
    std::string finish_error;
    if (!encoder.Finish(&finish_error) && ok) {
      ok = false;
      *error = finish_error;
    }
  }
  sigaction(SIGPIPE, &old, nullptr);
  std::error_code ec;
  if (ok) {
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
      *error = path + ": cannot write: " + ec.message();
      ok = false;
    }
  }
  if (!ok) std::filesystem::remove(tmp, ec);
  return ok;
}

}  // namespace forage::worker
