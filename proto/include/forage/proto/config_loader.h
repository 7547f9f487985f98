// Loading experiment configs and genome files, with validation at the edge.
//
// An experiment config is a text proto of forage.pb.ExperimentConfig
// (configs/*.textproto). Loading parses it, converts it to the sim_core structs
// and validates everything once: the parser's own checks (syntax, unknown
// fields, wrong types), sim::Validate() of the trial and of the genome, and the
// checks that only make sense for the proto (trials, the GA settings and its
// bounds). Every problem becomes a ConfigError naming the file, the line and
// column where the offending field is written, and the field's dotted path.
//
// Errors are values, never exceptions. All functions are thread-safe (they
// share no state) and take no ownership of their arguments.
#ifndef FORAGE_PROTO_CONFIG_LOADER_H_
#define FORAGE_PROTO_CONFIG_LOADER_H_

#include <string>
#include <string_view>
#include <vector>

#include "forage/proto/config_error.h"
#include "forage/proto/convert.h"
#include "forage/proto/forage.pb.h"
#include "forage/sim_core/config.h"

namespace forage::proto {

// A validated experiment: the message as parsed (with its defaults) and the
// plain structs the simulator and the GA take.
struct LoadedConfig {
  // The config as text: the file's text, or, when overrides were applied, the
  // resulting message printed as a text proto (what a run store keeps).
  std::string text;
  pb::ExperimentConfig proto;
  sim::TrialConfig trial;    // ToTrialConfig(proto)
  sim::Genome genome;        // ToGenome(proto.genome()): what forage-sim runs by default
  sim::GenomeBounds bounds;  // ToBounds(proto.ga().bounds())
};

// Reads, parses and validates the experiment config at `path`. Returns true
// and fills *out when there is no problem; otherwise appends every problem
// found to *errors (sorted by position) and leaves *out unchanged. Parse errors
// stop before validation, so a file with a syntax error reports only those.
[[nodiscard]] bool LoadExperimentFile(const std::string& path, LoadedConfig* out,
                                      std::vector<ConfigError>* errors);

// The same with command-line overrides applied after parsing and before
// validation, in order. Each is "FIELD=VALUE": FIELD a dotted path of singular
// fields ("robots", "model.robot_radius", "ga.population", "genome.pss"),
// VALUE in text-proto syntax ("0.1", "CPFA", "{pss: 0.5}", "[{x: 1 y: 2}]"; a
// string field's value may be written without quotes). The override replaces
// the field, a repeated or message field as a whole. A malformed override, or
// a validation problem of a field an override set, is reported as
// "--set FIELD=VALUE: field 'FIELD': ...".
[[nodiscard]] bool LoadExperimentFile(const std::string& path,
                                      const std::vector<std::string>& overrides, LoadedConfig* out,
                                      std::vector<ConfigError>* errors);

// The same, from text in memory (a config that arrived over the wire, or a
// test). `display_name` stands in for the file name in errors.
[[nodiscard]] bool LoadExperimentText(std::string_view text, const std::string& display_name,
                                      LoadedConfig* out, std::vector<ConfigError>* errors);
// The same with overrides, as LoadExperimentFile applies them.
[[nodiscard]] bool LoadExperimentText(std::string_view text, const std::string& display_name,
                                      const std::vector<std::string>& overrides, LoadedConfig* out,
                                      std::vector<ConfigError>* errors);

// Validates and converts a message that did not come from text (e.g. built in
// code). Errors name the field but have line 0.
[[nodiscard]] bool LoadExperimentMessage(const pb::ExperimentConfig& config,
                                         const std::string& display_name, LoadedConfig* out,
                                         std::vector<ConfigError>* errors);

// Reads a genome file and checks it against `bounds` (and for NaN). Accepted
// forms, told apart by the first non-blank character:
//   - a text proto of forage.pb.Genome:  pss: 0.5 prn: 0.001 ...
//   - JSON, either the genes alone:      {"pss": 0.5, "prn": 0.001, ...}
//     or wrapped:                        {"genome": {"pss": 0.5, ...}, ...}
//     In the wrapped form other top-level keys (fitness, generation, ...) are
//     ignored, so an exported best.json loads as it is; inside the genome an
//     unknown key is an error.
// USV may be given in degrees instead, as "usv_degrees" (JSON; best.json
// writes it). A gene that is absent takes its forage.pb.Genome default
// (GenesLeftOut lists them); a file that sets no gene at all (empty, or {}) is
// an error, and so is a run directory (the error names its best.json). Field paths are the
// gene names ("pss"), or "genome.pss" in the wrapped JSON form. Returns true and
// sets *out when there is no problem; otherwise appends to *errors and leaves
// *out unchanged.
[[nodiscard]] bool LoadGenomeFile(const std::string& path, const sim::GenomeBounds& bounds,
                                  sim::Genome* out, std::vector<ConfigError>* errors);

// The same with the default gene bounds (sim::GenomeBounds{}, docs/ga.md).
[[nodiscard]] bool LoadGenomeFile(const std::string& path, sim::Genome* out,
                                  std::vector<ConfigError>* errors);

// LoadGenomeFile from text in memory; `display_name` stands in for the file name.
[[nodiscard]] bool LoadGenomeText(std::string_view text, const std::string& display_name,
                                  const sim::GenomeBounds& bounds, sim::Genome* out,
                                  std::vector<ConfigError>* errors);

// What a valid config sets that will not do what it says, one sentence each
// (a CPFA's `nests`, which it ignores): the CLIs print them as warnings.
std::vector<std::string> ConfigWarnings(const pb::ExperimentConfig& config);

// The words a shell completes after --set: "FIELD=" for every singular field
// path of ExperimentConfig ("robots=", "model.profile=", "ga.population="),
// and "FIELD=VALUE" for each value of an enum field ("model.profile=CPFA_ARGOS").
std::vector<std::string> OverrideCompletions();

// The genes a genome file's text leaves out, in genome order: they take their
// defaults, which a caller should say (forage-sim warns). Empty for an ARGoS
// element (which names every gene) and for text that is not a genome.
std::vector<std::string> GenesLeftOut(std::string_view text);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_CONFIG_LOADER_H_
