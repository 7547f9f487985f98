#include "open_run.h"

#include <filesystem>
#include <iostream>
#include <vector>

namespace forage::master {

bool OpenRun(const std::string& dir, bool read_only, std::unique_ptr<RunStore>* store,
             proto::LoadedConfig* config) {
  std::string error;
  *store = read_only ? RunStore::OpenReadOnly(dir, &error) : RunStore::Open(dir, &error);
  if (!*store) {
    std::cerr << "forage-master: " << error << "\n";
    return false;
  }
  std::vector<proto::ConfigError> errors;
  if (!proto::LoadExperimentText((*store)->info().config_text, (*store)->info().config_name, config,
                                 &errors)) {
    std::cerr << "forage-master: the config stored in " << (*store)->path()
              << " no longer validates:\n"
              << proto::FormatErrors(errors);
    return false;
  }
  return true;
}

std::vector<std::string> RunOwnFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const char* name : {"run.db", "run.db-wal", "run.db-shm", "run.db-journal", "lock",
                           "master.log", "workers.log", "progress.jsonl", "endpoint", "keys"}) {
    files.push_back((std::filesystem::path(dir) / name).string());
  }
  return files;
}

}  // namespace forage::master
