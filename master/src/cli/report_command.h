// forage-master report: the run report of a run directory (run_report.h),
// written to a file or printed.
#ifndef FORAGE_MASTER_SRC_REPORT_COMMAND_H_
#define FORAGE_MASTER_SRC_REPORT_COMMAND_H_

#include <string>

namespace forage::master {

struct ReportOptions {
  std::string run_dir;
  std::string out;  // "" = stdout
};

// The exit code: 0, 2 when the directory holds no readable run (or nothing
// to report yet) or --out cannot be written, 1 when writing fails.
int ReportCommand(const ReportOptions& options);

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_REPORT_COMMAND_H_
