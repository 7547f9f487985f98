#include "forage/proto/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace forage::proto {

bool Flags::Parse(int argc, char** argv, int first, std::string* error) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.size() < 3 || arg.rfind("--", 0) != 0) {
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    const size_t eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const auto kind = kinds_.find(name);
    if (kind == kinds_.end()) {
      *error = "unknown flag --" + name;
      return false;
    }
    if (kind->second) {
      if (!inline_value) {
        if (i + 1 >= argc) {
          *error = "flag --" + name + " needs a value";
          return false;
        }
        value = argv[++i];
      }
    } else if (inline_value) {
      *error = "flag --" + name + " takes no value";
      return false;
    }
    values_[name] = value;
  }
  return true;
}

std::string Flags::Get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

bool Flags::GetInt(const std::string& name, int64_t fallback, int64_t* out,
                   std::string* error) const {
  if (!Has(name)) {
    *out = fallback;
    return true;
  }
  const std::string v = Get(name);
  char* end = nullptr;
  errno = 0;
  const long long parsed = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE) {
    *error = "flag --" + name + ": '" + v + "' is not an integer";
    return false;
  }
  *out = parsed;
  return true;
}

bool Flags::GetUint(const std::string& name, uint64_t fallback, uint64_t* out,
                    std::string* error) const {
  if (!Has(name)) {
    *out = fallback;
    return true;
  }
  const std::string v = Get(name);
  char* end = nullptr;
  errno = 0;
  const unsigned long long parsed = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || v[0] == '-' || *end != '\0' || errno == ERANGE) {
    *error = "flag --" + name + ": '" + v + "' is not a non-negative integer";
    return false;
  }
  *out = parsed;
  return true;
}

bool Flags::GetDouble(const std::string& name, double fallback, double* out,
                      std::string* error) const {
  if (!Has(name)) {
    *out = fallback;
    return true;
  }
  const std::string v = Get(name);
  char* end = nullptr;
  const double parsed = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(parsed)) {
    *error = "flag --" + name + ": '" + v + "' is not a number";
    return false;
  }
  *out = parsed;
  return true;
}

}  // namespace forage::proto
