// The shortest decimal text that reads back as the same double (std::to_chars),
// as every JSON output, ARGoS attribute and config message writes numbers.
#ifndef FORAGE_PROTO_DECIMAL_H_
#define FORAGE_PROTO_DECIMAL_H_

#include <charconv>
#include <string>

namespace forage::proto {

inline std::string ShortestDecimal(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

}  // namespace forage::proto

#endif  // FORAGE_PROTO_DECIMAL_H_
