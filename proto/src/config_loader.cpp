// Loading an experiment config: parse, convert, validate, locate each problem.
#include "forage/proto/config_loader.h"

#include <google/protobuf/stubs/strutil.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <utility>

#include "experiment_checks.h"
#include "forage/common/cli.h"
#include "read_file.h"
#include "text_locations.h"
#include "text_parser.h"

namespace forage::proto {

namespace {

using ParseInfoTree = google::protobuf::TextFormat::ParseInfoTree;

// Converts and validates a parsed message; `tree` is null when it did not come
// from text.
bool ValidateAndConvert(const pb::ExperimentConfig& config, const std::string& file,
                        const ParseInfoTree* tree, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  LoadedConfig loaded;
  loaded.proto = config;
  loaded.trial = ToTrialConfig(config);
  loaded.genome = ToGenome(config.genome());
  loaded.bounds = ToBounds(config.ga().bounds());

  std::vector<ConfigError> found;
  for (const sim::ConfigProblem& p : sim::Validate(loaded.trial)) {
    found.push_back(LocateProblem(file, config, tree, p));
  }
  for (const sim::ConfigProblem& p : CheckExperiment(config)) {
    found.push_back(LocateProblem(file, config, tree, p));
  }
  if (!found.empty()) {
    // In file order, as a compiler reports; problems of one field keep their order.
    std::stable_sort(found.begin(), found.end(), [](const ConfigError& a, const ConfigError& b) {
      return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    });
    errors->insert(errors->end(), found.begin(), found.end());
    return false;
  }
  *out = std::move(loaded);
  return true;
}

// Applies one "FIELD=VALUE" override to *config; sets *field to FIELD.
bool ApplyOverride(const std::string& override_text, pb::ExperimentConfig* config,
                   std::string* field, std::vector<ConfigError>* errors) {
  namespace gp = google::protobuf;
  const std::string where = "--set " + override_text;
  const size_t eq = override_text.find('=');
  *field = eq == std::string::npos ? override_text : override_text.substr(0, eq);
  auto fail = [&](const std::string& message) {
    errors->push_back({where, 0, 0, eq == std::string::npos ? "" : *field, message});
    return false;
  };
  if (eq == std::string::npos || eq == 0) return fail("expected FIELD=VALUE");
  std::string value = override_text.substr(eq + 1);
  // Resolve the path: every step but the last a singular message field.
  std::vector<const gp::FieldDescriptor*> steps;
  const gp::Descriptor* type = config->GetDescriptor();
  size_t start = 0;
  for (;;) {
    const size_t dot = field->find('.', start);
    const std::string name = field->substr(start, dot - start);
    const gp::FieldDescriptor* f = type == nullptr ? nullptr : type->FindFieldByName(name);
    if (f == nullptr) {
      std::vector<std::string> names;
      for (int i = 0; type != nullptr && i < type->field_count(); ++i) {
        names.push_back(type->field(i)->name());
      }
      const std::string near = cli::ClosestMatch(name, names);
      return fail("no such field" +
                  std::string(steps.empty()
                                  ? ""
                                  : " '" + name + "' in '" + field->substr(0, start - 1) + "'") +
                  (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
    steps.push_back(f);
    if (dot == std::string::npos) break;
    if (f->is_repeated() || f->cpp_type() != gp::FieldDescriptor::CPPTYPE_MESSAGE) {
      return fail("'" + name + "' has no fields to set one by one; set it whole");
    }
    type = f->message_type();
    start = dot + 1;
  }
  const gp::FieldDescriptor* last = steps.back();
  if (last->cpp_type() == gp::FieldDescriptor::CPPTYPE_STRING && !last->is_repeated() &&
      (value.empty() || (value[0] != '"' && value[0] != '\''))) {
    value = "\"" + gp::CEscape(value) + "\"";
  }
  // As text: "a { b { c: VALUE } }", parsed strictly like a config file.
  std::string text;
  for (size_t k = 0; k + 1 < steps.size(); ++k) text += steps[k]->name() + " { ";
  text += last->name() + ": " + value;
  for (size_t k = 0; k + 1 < steps.size(); ++k) text += " }";
  pb::ExperimentConfig parsed;
  ParseInfoTree tree;
  std::vector<ConfigError> parse_errors;
  if (!ParseTextProto(text, where, &parsed, &tree, &parse_errors)) {
    if (last->cpp_type() == gp::FieldDescriptor::CPPTYPE_ENUM) {
      std::string names;
      for (int k = 0; k < last->enum_type()->value_count(); ++k) {
        names += (k ? ", " : "") + last->enum_type()->value(k)->name();
      }
      return fail("'" + override_text.substr(eq + 1) + "' is not one of " + names);
    }
    return fail("cannot read the value '" + override_text.substr(eq + 1) +
                "': " + parse_errors.front().message);
  }
  // One field only: "robots=3 targets: 5" parses, but sets two.
  const gp::Message* level = &parsed;
  for (size_t k = 0; k < steps.size(); ++k) {
    std::vector<const gp::FieldDescriptor*> set;
    level->GetReflection()->ListFields(*level, &set);
    const bool cleared = set.empty() && k + 1 == steps.size() && steps[k]->is_repeated();  // =[]
    if (!cleared && (set.size() != 1 || set[0] != steps[k])) {
      return fail("the value '" + override_text.substr(eq + 1) +
                  "' sets more than this field; give each field its own --set");
    }
    if (k + 1 < steps.size()) level = &level->GetReflection()->GetMessage(*level, steps[k]);
  }
  // Replace, not merge: clear the field first.
  gp::Message* at = config;
  for (size_t k = 0; k + 1 < steps.size(); ++k) {
    at = at->GetReflection()->MutableMessage(at, steps[k]);
  }
  at->GetReflection()->ClearField(at, last);
  config->MergeFrom(parsed);
  return true;
}

// Parses `text`, applies the overrides in order, validates and converts; the
// one path behind every text loader.
bool LoadFromText(std::string_view text, const std::string& display_name,
                  const std::vector<std::string>& overrides, LoadedConfig* out,
                  std::vector<ConfigError>* errors) {
  pb::ExperimentConfig config;
  ParseInfoTree tree;
  if (!ParseTextProto(text, display_name, &config, &tree, errors)) return false;
  std::vector<std::string> paths;
  bool ok = true;
  for (const std::string& o : overrides) {
    std::string field;
    ok = ApplyOverride(o, &config, &field, errors) && ok;
    paths.push_back(field);
  }
  if (!ok) return false;
  std::vector<ConfigError> found;
  if (!ValidateAndConvert(config, display_name, &tree, out, &found)) {
    // A problem of an overridden field is the override's, not the file's.
    for (ConfigError& e : found) {
      for (size_t k = overrides.size(); k-- > 0;) {
        const std::string& p = paths[k];
        if (e.field == p || e.field.rfind(p + ".", 0) == 0 || e.field.rfind(p + "[", 0) == 0) {
          e = {"--set " + overrides[k], 0, 0, e.field, e.message};
          break;
        }
      }
    }
    // The overrides' own problems first: the file's fields that fail with
    // them (defaults derived from an overridden value) follow from them.
    std::stable_partition(found.begin(), found.end(),
                          [](const ConfigError& e) { return e.file.rfind("--set ", 0) == 0; });
    errors->insert(errors->end(), found.begin(), found.end());
    return false;
  }
  if (overrides.empty()) {
    out->text = std::string(text);
  } else {
    google::protobuf::TextFormat::PrintToString(out->proto, &out->text);
  }
  return true;
}

}  // namespace

namespace {

void AddFieldPaths(const google::protobuf::Descriptor* type, const std::string& prefix,
                   std::vector<std::string>* out) {
  using google::protobuf::FieldDescriptor;
  for (int i = 0; i < type->field_count(); ++i) {
    const FieldDescriptor* f = type->field(i);
    const std::string path = prefix + f->name();
    out->push_back(path + "=");
    if (f->is_repeated()) continue;
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      AddFieldPaths(f->message_type(), path + ".", out);
    } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
      for (int v = 0; v < f->enum_type()->value_count(); ++v) {
        out->push_back(path + "=" + f->enum_type()->value(v)->name());
      }
    }
  }
}

}  // namespace

std::vector<std::string> ConfigWarnings(const pb::ExperimentConfig& config) {
  std::vector<std::string> warnings;
  if (config.algorithm() == pb::CPFA && config.has_nests() && config.nests() != 1) {
    warnings.push_back("field 'nests': " + std::to_string(config.nests()) +
                       " is ignored: a CPFA has one nest, at (0, 0) (set algorithm: MPFA for " +
                       std::to_string(config.nests()) + " nests)");
  }
  return warnings;
}

std::vector<std::string> OverrideCompletions() {
  std::vector<std::string> words;
  AddFieldPaths(pb::ExperimentConfig::descriptor(), "", &words);
  return words;
}

bool LoadExperimentText(std::string_view text, const std::string& display_name, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  return LoadFromText(text, display_name, {}, out, errors);
}

bool LoadExperimentText(std::string_view text, const std::string& display_name,
                        const std::vector<std::string>& overrides, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  return LoadFromText(text, display_name, overrides, out, errors);
}

bool LoadExperimentFile(const std::string& path, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  return LoadExperimentFile(path, {}, out, errors);
}

bool LoadExperimentFile(const std::string& path, const std::vector<std::string>& overrides,
                        LoadedConfig* out, std::vector<ConfigError>* errors) {
  std::string text;
  if (!ReadTextFile(path, &text, errors)) return false;
  // A file that sets nothing is more likely a mistake (the wrong file, an
  // empty output of a script) than a wish for every default: say which.
  if (overrides.empty()) {
    pb::ExperimentConfig parsed;
    ParseInfoTree tree;
    std::vector<ConfigError> ignored;
    if (ParseTextProto(text, path, &parsed, &tree, &ignored) && parsed.ByteSizeLong() == 0) {
      errors->push_back({path, 0, 0, "",
                         "sets no field: write the fields you want (e.g. `algorithm: MPFA` "
                         "to run the defaults of docs/config.md)"});
      return false;
    }
  }
  std::vector<ConfigError> found;
  if (LoadFromText(text, path, overrides, out, &found)) return true;
  // A genome file given where the config goes (forage-sim run best.json).
  sim::Genome genome;
  std::vector<ConfigError> ignored;
  if (LoadGenomeText(text, path, sim::GenomeBounds{}, &genome, &ignored)) {
    found = {{path, 0, 0, "",
              "is a genome file, not an experiment config: give the config first and the "
              "genome as --genome " +
                  path}};
  }
  errors->insert(errors->end(), found.begin(), found.end());
  return false;
}

bool LoadExperimentMessage(const pb::ExperimentConfig& config, const std::string& display_name,
                           LoadedConfig* out, std::vector<ConfigError>* errors) {
  return ValidateAndConvert(config, display_name, nullptr, out, errors);
}

}  // namespace forage::proto
