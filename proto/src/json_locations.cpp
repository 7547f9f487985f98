#include "json_locations.h"

#include <algorithm>

namespace forage::proto {

TextPosition PositionOfOffset(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  const std::string_view before = text.substr(0, offset);
  const size_t newlines = static_cast<size_t>(std::count(before.begin(), before.end(), '\n'));
  const size_t line_start = before.rfind('\n');
  const size_t column = line_start == std::string_view::npos ? offset : offset - line_start - 1;
  return {static_cast<int>(newlines) + 1, static_cast<int>(column) + 1};
}

size_t FindJsonKey(std::string_view text, std::string_view key, size_t from) {
  std::string quoted = "\"";  // append(): see config_error.cpp on GCC 12's -Wrestrict
  quoted.append(key).append("\"");
  for (size_t at = text.find(quoted, from); at != std::string_view::npos;
       at = text.find(quoted, at + 1)) {
    const size_t next = text.find_first_not_of(" \t\r\n", at + quoted.size());
    if (next != std::string_view::npos && text[next] == ':') return at;
  }
  return std::string_view::npos;
}

TextPosition JsonErrorPosition(std::string_view text, std::string_view status_message,
                               std::string* reason) {
  *reason = std::string(status_message);
  // protobuf 3.21 (json_stream_parser.cc, ReportFailure): message, '\n', up to
  // 20 bytes of input either side of the failure, '\n', spaces, '^'.
  constexpr size_t kContext = 20;
  const size_t first_newline = status_message.find('\n');
  const size_t last_newline = status_message.rfind('\n');
  if (first_newline == std::string_view::npos || first_newline == last_newline) return {};
  const std::string_view caret_line = status_message.substr(last_newline + 1);
  if (caret_line.empty() || caret_line.back() != '^' ||
      caret_line.find_first_not_of(' ') != caret_line.size() - 1) {
    return {};
  }
  const std::string_view segment =
      status_message.substr(first_newline + 1, last_newline - first_newline - 1);
  const size_t caret = caret_line.size() - 1;  // bytes from the segment start to the failure
  if (segment.empty() || caret > segment.size()) return {};

  // The segment may occur more than once; the right one has the context
  // window the parser cuts around the failure.
  size_t chosen = std::string_view::npos;
  int occurrences = 0;
  for (size_t at = text.find(segment); at != std::string_view::npos;
       at = text.find(segment, at + 1)) {
    ++occurrences;
    const size_t failure = at + caret;
    const bool starts_right = at == (failure >= kContext ? failure - kContext : 0);
    const bool ends_right = at + segment.size() == std::min(failure + kContext, text.size());
    if (starts_right && ends_right) {
      chosen = at;
      break;
    }
  }
  if (chosen == std::string_view::npos && occurrences == 1) chosen = text.find(segment);
  if (chosen == std::string_view::npos) return {};
  *reason = std::string(status_message.substr(0, first_newline));
  return PositionOfOffset(text, chosen + caret);
}

}  // namespace forage::proto
