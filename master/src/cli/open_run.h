// Opening an existing run directory for a command: its store (read-only for
// status, export and verify) and the config it keeps, with every problem
// printed to stderr as "forage-master: ...".
#ifndef FORAGE_MASTER_SRC_OPEN_RUN_H_
#define FORAGE_MASTER_SRC_OPEN_RUN_H_

#include <memory>
#include <string>
#include <vector>

#include "forage/master/store/run_store.h"
#include "forage/proto/config_loader.h"

namespace forage::master {

// False (the problem printed) when the store cannot be opened or its config
// no longer validates.
[[nodiscard]] bool OpenRun(const std::string& dir, bool read_only, std::unique_ptr<RunStore>* store,
                           proto::LoadedConfig* config);

// The files a run directory keeps for itself (its store and the store's
// journals, lock, logs, progress, endpoint and the keys directory),
// which no export may replace. The exports' own files are not among them.
std::vector<std::string> RunOwnFiles(const std::string& dir);

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_OPEN_RUN_H_
