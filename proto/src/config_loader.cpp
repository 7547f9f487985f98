// Loading an experiment config: parse, convert, validate, locate each problem.
#include "forage/proto/config_loader.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <utility>

#include "experiment_checks.h"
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

}  // namespace

bool LoadExperimentText(std::string_view text, const std::string& display_name, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  pb::ExperimentConfig config;
  ParseInfoTree tree;
  if (!ParseTextProto(text, display_name, &config, &tree, errors)) return false;
  return ValidateAndConvert(config, display_name, &tree, out, errors);
}

bool LoadExperimentFile(const std::string& path, LoadedConfig* out,
                        std::vector<ConfigError>* errors) {
  std::string text;
  if (!ReadTextFile(path, &text, errors)) return false;
  return LoadExperimentText(text, path, out, errors);
}

bool LoadExperimentMessage(const pb::ExperimentConfig& config, const std::string& display_name,
                           LoadedConfig* out, std::vector<ConfigError>* errors) {
  return ValidateAndConvert(config, display_name, nullptr, out, errors);
}

}  // namespace forage::proto
