#include "forage/proto/json_document.h"

#include <google/protobuf/util/json_util.h>

#include <stdexcept>

#include "forage/proto/profile_defaults.h"

namespace forage::proto {

namespace {

std::string Print(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.preserve_proto_field_names = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) {
    throw std::runtime_error("cannot print " + message.GetTypeName() +
                             " as JSON: " + std::string(status.message()));
  }
  if (out.empty() || out.back() != '\n') out += '\n';  // add_whitespace ends with one
  return out;
}

}  // namespace

std::string ToJsonDocument(const google::protobuf::Message& message) {
  return Print(message, /*pretty=*/true);
}

std::string ToJsonLine(const google::protobuf::Message& message) {
  return Print(message, /*pretty=*/false);
}

namespace {

void FillDefaults(google::protobuf::Message* message) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Descriptor* descriptor = message->GetDescriptor();
  const google::protobuf::Reflection* reflection = message->GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    if (field->is_repeated()) continue;
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_MESSAGE:
        FillDefaults(reflection->MutableMessage(message, field));
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        reflection->SetInt32(message, field, reflection->GetInt32(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        reflection->SetInt64(message, field, reflection->GetInt64(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        reflection->SetUInt32(message, field, reflection->GetUInt32(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        reflection->SetUInt64(message, field, reflection->GetUInt64(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        reflection->SetDouble(message, field, reflection->GetDouble(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        reflection->SetFloat(message, field, reflection->GetFloat(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        reflection->SetBool(message, field, reflection->GetBool(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_ENUM:
        reflection->SetEnum(message, field, reflection->GetEnum(*message, field));
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        reflection->SetString(message, field, reflection->GetString(*message, field));
        break;
    }
  }
}

}  // namespace

pb::ExperimentConfig WithDefaultsFilled(const pb::ExperimentConfig& config) {
  pb::ExperimentConfig out = config;
  ApplyProfileDefaults(out.mutable_model());
  const bool had_genome = out.has_genome();
  FillDefaults(&out);
  if (!had_genome) out.clear_genome();
  // The nest count in effect rather than the field's default: CPFA has one
  // nest, and explicit positions without a count give their number.
  if (config.algorithm() == pb::CPFA) {
    out.set_nests(1);
  } else if (!config.has_nests() && config.nest_positions_size() > 0) {
    out.set_nests(config.nest_positions_size());
  }
  return out;
}

}  // namespace forage::proto
