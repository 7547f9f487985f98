// forage-master status: a run's generations, best genome and state, as text
// or as the JSON document RunStatus (reports.proto, schema forage.status/1),
// once or following the run until it finishes.
#ifndef FORAGE_MASTER_SRC_STATUS_COMMAND_H_
#define FORAGE_MASTER_SRC_STATUS_COMMAND_H_

#include <string>

namespace forage::master {

struct StatusOptions {
  std::string run_dir;
  bool json = false;
  // Keep reading the store (every poll_seconds) and print each generation as
  // it is stored, until the run has finished.
  bool follow = false;
  double poll_seconds = 1.0;
};

// The exit code: 0, or 2 when the directory holds no readable run, 1 when
// its store cannot be read.
int StatusCommand(const StatusOptions& options);

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_STATUS_COMMAND_H_
