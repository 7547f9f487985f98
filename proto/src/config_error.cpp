// Formatting of ConfigError for people: compiler-style "file:line:col: ...".
#include "forage/proto/config_error.h"

#include <string>
#include <vector>

namespace forage::proto {

std::string ConfigError::ToString() const {
  // Built with append(): GCC 12 at -O2 reports a false -Wrestrict for
  // `s += ":" + std::to_string(n)` (GCC bug 105329).
  std::string s = file;
  if (line > 0) {
    s.append(":").append(std::to_string(line));
    if (column > 0) s.append(":").append(std::to_string(column));
  }
  s.append(": ");
  if (!field.empty()) s.append("field '").append(field).append("': ");
  s.append(message);
  return s;
}

std::string FormatErrors(const std::vector<ConfigError>& errors) {
  std::string s;
  for (const ConfigError& e : errors) s += e.ToString() + "\n";
  return s;
}

}  // namespace forage::proto
