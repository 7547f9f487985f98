// The current time as forage writes it everywhere (run stores, lock files,
// key certificates, progress lines): ISO 8601 in UTC to the second,
// "YYYY-MM-DDTHH:MM:SSZ". Not thread-safe (std::gmtime); call from one thread.
#ifndef FORAGE_COMMON_UTC_TIME_H_
#define FORAGE_COMMON_UTC_TIME_H_

#include <ctime>
#include <string>

namespace forage {

inline std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace forage

#endif  // FORAGE_COMMON_UTC_TIME_H_
