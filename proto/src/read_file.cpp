#include "read_file.h"

#include "forage/common/read_file.h"

namespace forage::proto {

bool ReadTextFile(const std::string& path, std::string* text, std::vector<ConfigError>* errors) {
  std::string reason;
  if (!ReadInputFile(path, text, &reason)) {
    errors->push_back({path, 0, 0, "", reason});
    return false;
  }
  return true;
}

}  // namespace forage::proto
