// Reading a whole input file (a config, a genome) safely: only a regular file,
// and only up to a size cap, so that /dev/zero, a FIFO or a huge file given by
// mistake is refused with a message instead of hanging or exhausting memory.
#ifndef FORAGE_COMMON_READ_FILE_H_
#define FORAGE_COMMON_READ_FILE_H_

#include <cstddef>
#include <string>

namespace forage {

// The largest input file forage reads, bytes (16 MiB; a config is a few KB).
inline constexpr size_t kMaxInputFileBytes = size_t{16} << 20;

// Reads the file at `path` into *text. On failure returns false and sets
// *error to the reason, without the path ("is a directory, not a file",
// "cannot open: No such file or directory", "is larger than 16 MiB", ...).
[[nodiscard]] bool ReadInputFile(const std::string& path, std::string* text, std::string* error,
                                 size_t max_bytes = kMaxInputFileBytes);

}  // namespace forage

#endif  // FORAGE_COMMON_READ_FILE_H_
