// The exit codes of every forage binary, in one place.
#ifndef FORAGE_COMMON_EXIT_CODES_H_
#define FORAGE_COMMON_EXIT_CODES_H_

namespace forage {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntime = 1;   // a runtime failure, or interrupted (resume continues)
inline constexpr int kExitBadInput = 2;  // bad flags, config, genome or run directory

}  // namespace forage

#endif  // FORAGE_COMMON_EXIT_CODES_H_
