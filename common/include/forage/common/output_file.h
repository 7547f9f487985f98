// Writing a command's output file (a report, an export, a picture): checked
// before the command does its work, so that a mistyped path fails at once and
// not after minutes of trials, and written whole or not at all, so that a
// reader never sees half a file and a failed write leaves the old one as it
// was. An output may never replace one of the command's own inputs.
#ifndef FORAGE_COMMON_OUTPUT_FILE_H_
#define FORAGE_COMMON_OUTPUT_FILE_H_

#include <string>
#include <string_view>
#include <vector>

namespace forage {

// Whether `path` can take an output: it is not a directory, its directory
// exists and is writable, and it is none of `protected_paths` (files the
// command reads or that belong to a run; a directory there protects every
// file directly in it). Paths that do not exist protect nothing. On failure
// sets *error to the reason, starting with the path.
[[nodiscard]] bool CheckOutputPath(const std::string& path,
                                   const std::vector<std::string>& protected_paths,
                                   std::string* error);

// Writes `text` to `path` through a new temporary file in the same directory
// and a rename over `path`. On failure removes the temporary file, leaves
// `path` untouched and sets *error to the reason, starting with the path.
[[nodiscard]] bool WriteOutputFile(const std::string& path, std::string_view text,
                                   std::string* error);

}  // namespace forage

#endif  // FORAGE_COMMON_OUTPUT_FILE_H_
