#include "forage/master/output/terminal.h"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <mutex>

namespace forage::master {

namespace {

constexpr const char* kPattern = "[%H:%M:%S.%e] [%l] %v";

// The state shared by the bar and the sinks. `mutex` orders every write to
// stderr and stdout that this module makes.
struct Screen {
  std::mutex mutex;
  bool tty = false;
  bool quiet = false;
  std::string bar;  // shown when non-empty
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
};

Screen& TheScreen() {
  static Screen screen;
  return screen;
}

// Erases the bar's line. REQUIRES: screen.mutex held.
void EraseBar(Screen& screen) {
  if (screen.tty && !screen.bar.empty()) std::fputs("\r\033[K", stderr);
}

// Draws the bar. REQUIRES: screen.mutex held.
void DrawBar(Screen& screen) {
  if (screen.tty && !screen.quiet && !screen.bar.empty()) {
    std::fputs(screen.bar.c_str(), stderr);
  }
  std::fflush(stderr);
}

// Log records to stderr, around the bar.
class BarAwareSink : public spdlog::sinks::base_sink<spdlog::details::null_mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t formatted;
    formatter_->format(msg, formatted);
    Screen& screen = TheScreen();
    std::lock_guard<std::mutex> lock(screen.mutex);
    EraseBar(screen);
    std::fwrite(formatted.data(), 1, formatted.size(), stderr);
    DrawBar(screen);
  }
  void flush_() override { std::fflush(stderr); }
};

}  // namespace

void SetUpTerminal(const TerminalOptions& options) {
  Screen& screen = TheScreen();
  screen.tty = isatty(STDERR_FILENO) == 1;
  screen.quiet = options.quiet;
  auto sink = std::make_shared<BarAwareSink>();
  sink->set_pattern(kPattern);
  sink->set_level(options.quiet ? spdlog::level::warn : spdlog::level::info);
  auto logger = std::make_shared<spdlog::logger>("forage-master", sink);
  logger->set_level(spdlog::level::info);
  logger->flush_on(spdlog::level::info);
  // A sink that cannot write (master.log on a full disk) must not end the run.
  logger->set_error_handler([](const std::string& message) {
    static std::atomic<bool> said{false};
    if (!said.exchange(true)) {
      std::fprintf(stderr, "forage-master: cannot write a log record (%s); the run goes on\n",
                   message.c_str());
    }
  });
  spdlog::set_default_logger(logger);
}

bool AddLogFile(const std::string& path, std::string* error) {
  try {
    auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
    file->set_pattern(kPattern);
    file->set_level(spdlog::level::info);
    spdlog::default_logger()->sinks().push_back(file);
    std::lock_guard<std::mutex> lock(TheScreen().mutex);
    TheScreen().file = file;
    return true;
  } catch (const spdlog::spdlog_ex& e) {
    *error = e.what();
    return false;
  }
}

bool BarEnabled() {
  const Screen& screen = TheScreen();
  return screen.tty && !screen.quiet;
}

void ShowBar(const std::string& text) {
  Screen& screen = TheScreen();
  std::lock_guard<std::mutex> lock(screen.mutex);
  EraseBar(screen);
  screen.bar = text;
  DrawBar(screen);
}

void ClearBar() { ShowBar(""); }

void PrintProgressLine(const std::string& line) {
  Screen& screen = TheScreen();
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
  {
    std::lock_guard<std::mutex> lock(screen.mutex);
    EraseBar(screen);
    screen.bar.clear();
    std::fflush(stderr);
    if (!screen.quiet) {
      std::fputs(line.c_str(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
    }
    file = screen.file;
  }
  if (file) {
    try {
      spdlog::details::log_msg msg("forage-master", spdlog::level::info, line);
      file->log(msg);
      file->flush();
    } catch (const spdlog::spdlog_ex& e) {
      // A full disk, say: the log is not the run. Say so once and stop writing it;
      // the store reports its own failures.
      std::lock_guard<std::mutex> lock(screen.mutex);
      if (screen.file == file) {
        screen.file.reset();
        std::fprintf(stderr, "forage-master: %s; master.log gets no more progress lines\n",
                     e.what());
      }
    }
  }
}

}  // namespace forage::master
