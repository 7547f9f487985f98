#include "text_locations.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <charconv>
#include <map>
#include <vector>

namespace forage::proto {

namespace gp = google::protobuf;

namespace {

// One segment of a field path: "nest_positions[2]" -> {"nest_positions", 2}.
struct PathSegment {
  std::string_view name;
  int index = -1;  // -1 = no index written
};

bool ParseSegment(std::string_view text, PathSegment* out) {
  const size_t bracket = text.find('[');
  out->name = text.substr(0, bracket);
  out->index = -1;
  if (out->name.empty()) return false;
  if (bracket == std::string_view::npos) return true;
  if (text.back() != ']') return false;
  const char* first = text.data() + bracket + 1;
  const char* last = text.data() + text.size() - 1;
  const auto [end, error] = std::from_chars(first, last, out->index);
  return error == std::errc() && end == last && out->index >= 0;
}

std::string Join(const std::string& parent, std::string_view name) {
  return parent.empty() ? std::string(name) : parent + "." + std::string(name);
}

}  // namespace

FieldLocation LocateField(const gp::Message& message, const gp::TextFormat::ParseInfoTree* tree,
                          std::string_view path) {
  FieldLocation best;
  if (tree != nullptr) best = {1, 1, false};  // the top-level message starts the text
  const gp::Message* current = &message;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    PathSegment segment;
    if (!ParseSegment(path.substr(start, dot == std::string_view::npos ? dot : dot - start),
                      &segment)) {
      return best;
    }
    const gp::Reflection* reflection = current->GetReflection();
    const gp::FieldDescriptor* field =
        current->GetDescriptor()->FindFieldByName(std::string(segment.name));
    if (field == nullptr) return best;

    // ParseInfoTree wants index -1 for a singular field and a real index for a
    // repeated one.
    int index = -1;
    bool present = false;
    if (field->is_repeated()) {
      index = segment.index < 0 ? 0 : segment.index;
      present = index < reflection->FieldSize(*current, field);
    } else {
      if (segment.index >= 0) return best;
      present = reflection->HasField(*current, field);
    }
    if (!present) return best;

    if (tree != nullptr) {
      gp::TextFormat::ParseLocation where = tree->GetLocation(field, index);
      // The list syntax "f: [a, b]" records one place for the whole list.
      if (where.line < 0 && index > 0) where = tree->GetLocation(field, 0);
      if (where.line >= 0) best = {where.line + 1, where.column + 1, false};
    }
    if (dot == std::string_view::npos) {
      best.written = true;
      return best;
    }
    if (field->cpp_type() != gp::FieldDescriptor::CPPTYPE_MESSAGE) return best;
    current = index >= 0 ? &reflection->GetRepeatedMessage(*current, field, index)
                         : &reflection->GetMessage(*current, field);
    if (tree != nullptr) tree = tree->GetTreeForNested(field, index);
    start = dot + 1;
  }
}

ConfigError LocateProblem(const std::string& file, const gp::Message& message,
                          const gp::TextFormat::ParseInfoTree* tree,
                          const sim::ConfigProblem& problem, const std::string& prefix) {
  const std::string field = prefix + problem.field;
  const FieldLocation where = LocateField(message, tree, field);
  std::string text = problem.message;
  if (!where.written) {
    text += tree != nullptr ? " (the default value: the field is not written in the file)"
                            : " (the default value: the field is not set)";
  }
  return {file, where.line, where.column, field, text};
}

namespace {

class SilentErrors : public gp::io::ErrorCollector {
 public:
  void AddError(int /*line*/, gp::io::ColumnNumber /*column*/,
                const std::string& /*message*/) override {}
};

// Follows the tokens of a text proto, keeping the path of the field being
// parsed. It knows just enough of the grammar for that: "name: value",
// "name { ... }" / "name: { ... }" / "<...>", and lists "name: [v, {..}, ...]".
class FieldTracker {
 public:
  explicit FieldTracker(const gp::Descriptor& root) { frames_.push_back({&root, "", {}, {}}); }

  void Feed(const gp::io::Tokenizer::Token& token) {
    using Token = gp::io::Tokenizer;
    const std::string& text = token.text;
    switch (token.type) {
      case Token::TYPE_IDENTIFIER:
        if (expect_value_) {  // an enum value, true/false, inf, nan
          StartValue();
        } else {
          StartField(text);
        }
        return;
      case Token::TYPE_INTEGER:
      case Token::TYPE_FLOAT:
      case Token::TYPE_STRING:
        if (expect_value_) StartValue();  // else the second part of "a" "b"
        return;
      case Token::TYPE_SYMBOL:
        break;
      default:
        return;
    }
    if (text == ":") {
      expect_value_ = true;
    } else if (text == "[") {
      // After ':' a list opens; elsewhere '[' names an extension, not tracked.
      if (expect_value_) field_.in_list = true;
    } else if (text == "]") {
      field_.in_list = false;
      expect_value_ = false;
    } else if (text == ",") {
      if (field_.in_list) expect_value_ = true;
    } else if (text == "{" || text == "<") {
      StartValue();
      const gp::Descriptor* type =
          field_.descriptor != nullptr ? field_.descriptor->message_type() : nullptr;
      frames_.push_back({type, path_, {}, field_});
      field_ = {};
    } else if (text == "}" || text == ">") {
      if (frames_.size() > 1) {
        field_ = frames_.back().parent_field;
        path_ = frames_.back().path;
        frames_.pop_back();
      }
      expect_value_ = false;
    }
    // '-' (a sign) and ';' (a separator) change nothing.
  }

  const std::string& path() const { return path_; }
  // The innermost message not yet closed; "" for the top level.
  const std::string& open_message() const { return frames_.back().path; }

 private:
  struct Field {
    std::string name;
    std::string path;                                 // without the element index
    const gp::FieldDescriptor* descriptor = nullptr;  // null for an unknown name
    bool in_list = false;
  };
  struct Frame {
    const gp::Descriptor* descriptor;  // null inside a field that is unknown
    std::string path;
    std::map<std::string, int> elements_seen;  // per repeated field
    Field parent_field;                        // the field this message is a value of
  };

  void StartField(const std::string& name) {
    const Frame& frame = frames_.back();
    const gp::FieldDescriptor* descriptor =
        frame.descriptor != nullptr ? frame.descriptor->FindFieldByName(name) : nullptr;
    field_ = {name, Join(frame.path, name), descriptor, false};
    path_ = field_.path;
  }

  // A value (scalar or message) of the current field begins: name its element.
  void StartValue() {
    expect_value_ = false;
    if (field_.descriptor != nullptr && field_.descriptor->is_repeated()) {
      const int index = frames_.back().elements_seen[field_.name]++;
      path_ = field_.path + "[" + std::to_string(index) + "]";
    }
  }

  std::vector<Frame> frames_;
  Field field_;
  std::string path_;
  bool expect_value_ = false;
};

}  // namespace

ErrorContext ErrorContextAt(std::string_view text, const gp::Descriptor& root, int line,
                            int column) {
  gp::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  SilentErrors silent;
  gp::io::Tokenizer tokenizer(&input, &silent);
  // The settings TextFormat's parser uses, so that positions agree with it.
  tokenizer.set_comment_style(gp::io::Tokenizer::SH_COMMENT_STYLE);
  tokenizer.set_allow_f_after_float(true);
  FieldTracker tracker(root);
  ErrorContext context;
  context.at_end = true;
  while (tokenizer.Next()) {
    const gp::io::Tokenizer::Token& token = tokenizer.current();
    if (token.line > line || (token.line == line && token.column >= column)) {
      context.at_end = false;
      break;
    }
    tracker.Feed(token);
    context.previous_line = token.line;
    context.previous_column = token.column;
  }
  context.field = context.at_end ? tracker.open_message() : tracker.path();
  return context;
}

}  // namespace forage::proto
