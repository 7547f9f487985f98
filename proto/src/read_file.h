// Reading a whole input file, with a ConfigError when that fails.
#ifndef FORAGE_PROTO_READ_FILE_H_
#define FORAGE_PROTO_READ_FILE_H_

#include <string>
#include <vector>

#include "forage/proto/config_error.h"

namespace forage::proto {

// Reads the file at `path` into *text. On failure appends an error naming the
// path and the reason (line 0) and returns false.
bool ReadTextFile(const std::string& path, std::string* text, std::vector<ConfigError>* errors);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_READ_FILE_H_
