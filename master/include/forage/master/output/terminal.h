// What forage-master writes to the terminal, from one place so that nothing
// garbles: log records and the live progress bar share stderr, and a record
// clears the bar, prints, and redraws it; per-generation lines go to stdout
// (after the bar is cleared). Records also go to a log file in the run
// directory once one is opened. Local workers write to their own log file
// (LocalWorkers), never to this terminal.
//
// Thread-safe: the bar and every record are written under one mutex.
#ifndef FORAGE_MASTER_OUTPUT_TERMINAL_H_
#define FORAGE_MASTER_OUTPUT_TERMINAL_H_

#include <string>

namespace forage::master {

struct TerminalOptions {
  bool quiet = false;  // warnings and errors only: no bar, no progress lines, no info records
};

// Installs the master's logger: records to stderr through the bar-aware sink,
// in the format "[HH:MM:SS.mmm] [level] message". Call once from main().
void SetUpTerminal(const TerminalOptions& options);

// Also writes every record (info and above, even with --quiet) and every
// progress line to `path`, appending. Returns false and sets *error when the
// file cannot be opened; logging to the terminal goes on regardless.
[[nodiscard]] bool AddLogFile(const std::string& path, std::string* error);

// True when the bar would be shown (stderr is a terminal and not --quiet).
[[nodiscard]] bool BarEnabled();

// Shows `text` as the live bar (replacing any bar shown), or clears it.
void ShowBar(const std::string& text);
void ClearBar();

// A per-generation progress line: clears the bar, prints `line` (without its
// newline) to stdout unless quiet, and writes it to the log file.
void PrintProgressLine(const std::string& line);

}  // namespace forage::master

#endif  // FORAGE_MASTER_OUTPUT_TERMINAL_H_
