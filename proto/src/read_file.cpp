#include "read_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace forage::proto {

bool ReadTextFile(const std::string& path, std::string* text, std::vector<ConfigError>* errors) {
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored)) {
    errors->push_back({path, 0, 0, "", "is a directory, not a file"});
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    errors->push_back({path, 0, 0, "", std::string("cannot open: ") + std::strerror(errno)});
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    errors->push_back({path, 0, 0, "", std::string("cannot read: ") + std::strerror(errno)});
    return false;
  }
  *text = buffer.str();
  return true;
}

}  // namespace forage::proto
