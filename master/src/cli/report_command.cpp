#include "report_command.h"

#include <iostream>
#include <memory>

#include "forage/common/exit_codes.h"
#include "forage/common/output_file.h"
#include "forage/master/output/run_report.h"
#include "open_run.h"

namespace forage::master {

int ReportCommand(const ReportOptions& o) {
  std::string error;
  if (!o.out.empty() && !CheckOutputPath(o.out, RunOwnFiles(o.run_dir), &error)) {
    std::cerr << "forage-master: --out " << error << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<RunStore> store;
  proto::LoadedConfig config;
  if (!OpenRun(o.run_dir, /*read_only=*/true, &store, &config)) return kExitBadInput;
  std::string html;
  if (!RunReportHtml(*store, o.run_dir, &html, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitBadInput;
  }
  if (o.out.empty()) {
    std::cout << html;
    return kExitOk;
  }
  if (!WriteOutputFile(o.out, html, &error)) {
    std::cerr << "forage-master: " << error << "\n";
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace forage::master
