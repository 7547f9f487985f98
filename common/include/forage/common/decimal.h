// The shortest decimal text that reads back as the same double (std::to_chars),
// as the CSV outputs, ARGoS attributes and messages write numbers. (The JSON
// documents go through protobuf's JSON mapping, which writes up to 17
// significant digits: other digits, the same double.)
#ifndef FORAGE_COMMON_DECIMAL_H_
#define FORAGE_COMMON_DECIMAL_H_

#include <charconv>
#include <string>

namespace forage::common {

inline std::string ShortestDecimal(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

}  // namespace forage::common

#endif  // FORAGE_COMMON_DECIMAL_H_
