// A small command-line parser: positional arguments plus --name VALUE /
// --name=VALUE options and --switch flags, each declared before parsing so that
// an unknown or malformed flag is an error that names it.
#ifndef FORAGE_PROTO_FLAGS_H_
#define FORAGE_PROTO_FLAGS_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace forage::proto {

// The exit codes of every forage binary (DESIGN.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntime = 1;   // a runtime failure, or interrupted
inline constexpr int kExitBadInput = 2;  // bad flags, config or run directory

class Flags {
 public:
  // Declares --name taking a value, or a switch taking none.
  void Value(const std::string& name) { kinds_[name] = true; }
  void Switch(const std::string& name) { kinds_[name] = false; }

  // Parses argv[first..argc). Returns false and sets *error on an unknown flag
  // or a missing value.
  bool Parse(int argc, char** argv, int first, std::string* error);

  const std::vector<std::string>& positional() const { return positional_; }
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::string Get(const std::string& name, const std::string& fallback = "") const;

  // Typed getters: false and *error when the value does not parse.
  bool GetInt(const std::string& name, int64_t fallback, int64_t* out, std::string* error) const;
  bool GetUint(const std::string& name, uint64_t fallback, uint64_t* out, std::string* error) const;
  bool GetDouble(const std::string& name, double fallback, double* out, std::string* error) const;

 private:
  std::map<std::string, bool> kinds_;  // name -> takes a value
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

}  // namespace forage::proto

#endif  // FORAGE_PROTO_FLAGS_H_
