// Mapping between dotted field paths and places in a text proto, both ways.
//
// Field paths are what sim::Validate() and the proto checks report:
// segments joined by '.', each a field name with an index for repeated fields,
// e.g. "model.robot_radius", "nest_positions[2]", "nest_positions[2].x".
// A repeated field named without an index means its first element.
#ifndef FORAGE_PROTO_TEXT_LOCATIONS_H_
#define FORAGE_PROTO_TEXT_LOCATIONS_H_

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <string>
#include <string_view>

#include "forage/proto/config_error.h"
#include "forage/sim_core/config.h"

namespace forage::proto {

struct FieldLocation {
  int line = 0;    // 1-based; 0 = no text to point into
  int column = 0;  // 1-based; 0 = unknown
  // True when the field itself is written in the text. False when it has its
  // default: the position is then that of its innermost written ancestor, or
  // 1:1 for the top-level message.
  bool written = false;
};

// Where `path` is written in the text that `message` was parsed from. `tree`
// is the parse info of that parse, or null for a message that did not come
// from text (then line = 0, and `written` still tells presence).
FieldLocation LocateField(const google::protobuf::Message& message,
                          const google::protobuf::TextFormat::ParseInfoTree* tree,
                          std::string_view path);

// A validation problem as a ConfigError at the place its field is written.
// `prefix` is prepended to the problem's field path ("genome." for the genes
// of an experiment). A field left at its default says so in the message.
ConfigError LocateProblem(const std::string& file, const google::protobuf::Message& message,
                          const google::protobuf::TextFormat::ParseInfoTree* tree,
                          const sim::ConfigProblem& problem, const std::string& prefix = "");

// What a parser error at a place of a text proto is about.
struct ErrorContext {
  // The dotted path of the field being parsed there (the field whose name or
  // value precedes the place). Resolved against the descriptors as far as they
  // exist; an unknown name still appears. Empty when no field precedes it.
  std::string field;
  // 0-based start of the token before the place; -1 if there is none.
  int previous_line = -1;
  int previous_column = -1;
  // The place is at the end of the text; `field` is then the innermost message
  // still open there ("model" when its '}' is missing), or empty.
  bool at_end = false;
};

// The context of a parser error at the 0-based (line, column) of `text`, a
// text proto of `root`. The parser reports some errors at the offending token
// and some just after it (an unknown field name at the ':' that follows it, an
// unknown enum value at the next token), so the field is taken from the tokens
// strictly before the place: that is right in both cases.
ErrorContext ErrorContextAt(std::string_view text, const google::protobuf::Descriptor& root,
                            int line, int column);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_TEXT_LOCATIONS_H_
