#include "text_parser.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <limits>

#include "forage/common/cli.h"
#include "text_locations.h"

namespace forage::proto {

namespace gp = google::protobuf;

namespace {

// The parser reports 0-based positions and a message that often omits the
// field ("Expected integer, got: \"x\""); the field is recovered from the text.
class Collector : public gp::io::ErrorCollector {
 public:
  Collector(std::string_view text, const std::string& file, const gp::Descriptor& root,
            std::vector<ConfigError>* errors)
      : text_(text), file_(file), root_(root), errors_(errors) {}

  void AddError(int line, gp::io::ColumnNumber column, const std::string& message) override {
    ++count_;
    if (line < 0) {
      errors_->push_back({file_, 0, 0, "", message});
      return;
    }
    const ErrorContext context = ErrorContextAt(text_, root_, line, column);
    if (ReportedAfterTheToken(message) && context.previous_line >= 0) {
      line = context.previous_line;
      column = context.previous_column;
    }
    std::string text = message + Suggestion(message);
    if (context.at_end) {
      text.erase(text.find_last_not_of(' ') + 1);  // "got: " names no token at the end
      text += context.field.empty()
                  ? " (end of file)"
                  : " (end of file inside '" + context.field + "': is a '}' missing?)";
    }
    errors_->push_back({file_, line + 1, column + 1, context.field, text});
  }

  int count() const { return count_; }

 private:
  // For protobuf's 'Message type "T" has no field named "x".': the field of T
  // that "x" is likely a typo of, as " (did you mean 'y'?)", else "".
  static std::string Suggestion(const std::string& message) {
    const std::string type_mark = "Message type \"", field_mark = "has no field named \"";
    const size_t type_at = message.find(type_mark), field_at = message.find(field_mark);
    if (type_at == std::string::npos || field_at == std::string::npos) return "";
    const size_t type_begin = type_at + type_mark.size();
    const size_t field_begin = field_at + field_mark.size();
    const std::string type_name =
        message.substr(type_begin, message.find('"', type_begin) - type_begin);
    const std::string name =
        message.substr(field_begin, message.find('"', field_begin) - field_begin);
    const gp::Descriptor* type =
        gp::DescriptorPool::generated_pool()->FindMessageTypeByName(type_name);
    if (type == nullptr) return "";
    std::vector<std::string> fields;
    for (int i = 0; i < type->field_count(); ++i) fields.push_back(type->field(i)->name());
    const std::string near = cli::ClosestMatch(name, fields);
    return near.empty() ? "" : " (did you mean '" + near + "'?)";
  }

  // protobuf 3.21's text parser reports these after consuming the offending
  // name or value, at the token that follows it (possibly on the next line);
  // they are moved back to the offending token. Any other message keeps the
  // parser's position, so a changed wording only costs precision.
  static bool ReportedAfterTheToken(const std::string& message) {
    for (const char* marker :
         {"has no field named", "Unknown enumeration value", "is specified multiple times"}) {
      if (message.find(marker) != std::string::npos) return true;
    }
    return false;
  }

  std::string_view text_;
  const std::string& file_;
  const gp::Descriptor& root_;
  std::vector<ConfigError>* errors_;
  int count_ = 0;
};

}  // namespace

bool ParseTextProto(std::string_view text, const std::string& file, gp::Message* message,
                    gp::TextFormat::ParseInfoTree* tree, std::vector<ConfigError>* errors) {
  if (text.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    errors->push_back({file, 0, 0, "", "too large to be a config"});
    return false;
  }
  Collector collector(text, file, *message->GetDescriptor(), errors);
  gp::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.WriteLocationsTo(tree);
  gp::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  const bool parsed = parser.Parse(&input, message);
  if (!parsed && collector.count() == 0) {
    errors->push_back({file, 0, 0, "", "not a valid text proto"});  // no reason given
  }
  return parsed && collector.count() == 0;
}

}  // namespace forage::proto
