#include "open_run.h"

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

}  // namespace forage::master
