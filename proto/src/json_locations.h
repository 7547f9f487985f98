// Places in a JSON text, for errors about JSON genome files.
//
// protobuf's JSON parser keeps no positions, so they are recovered from the
// text: a key is found by searching for it, a syntax error from the context
// snippet the parser appends to its message.
#ifndef FORAGE_PROTO_JSON_LOCATIONS_H_
#define FORAGE_PROTO_JSON_LOCATIONS_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace forage::proto {

struct TextPosition {
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based, in bytes; 0 = unknown
};

// The 1-based line and column of byte `offset` of `text`.
TextPosition PositionOfOffset(std::string_view text, size_t offset);

// The offset of the first object key "key" (its opening quote) at or after
// `from`: a quoted string followed by ':'. npos if there is none.
size_t FindJsonKey(std::string_view text, std::string_view key, size_t from = 0);

// Splits a JSON parser status message "reason\n<context>\n    ^" into the
// reason (*reason) and the position of the caret in `text`. The position is
// unknown ({0, 0}) when the message has no snippet, or the snippet cannot be
// found in the text; *reason is then the whole message.
TextPosition JsonErrorPosition(std::string_view text, std::string_view status_message,
                               std::string* reason);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_JSON_LOCATIONS_H_
