// Loading a genome file (text proto or JSON) and checking it against bounds.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <filesystem>
#include <string>
#include <vector>

#include "forage/proto/argos_element.h"
#include "forage/proto/config_loader.h"
#include "json_locations.h"
#include "read_file.h"
#include "text_locations.h"
#include "text_parser.h"

namespace forage::proto {

namespace {

namespace gp = google::protobuf;

// A genome file that sets no gene (empty, comments only, {} or
// {"genome": {}}) is most likely a mistake: it would run the default genome
// without a word.
bool NoGeneSet(const pb::Genome& message, const std::string& file,
               std::vector<ConfigError>* errors) {
  if (message.ByteSizeLong() != 0) return false;
  errors->push_back({file, 1, 1, "",
                     "sets no gene: give the genes (pss, prn, usv, risd, rsf, rlp, rpd) whose "
                     "values differ from the defaults, or leave out --genome"});
  return true;
}

bool StartsWithBrace(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && text[first] == '{';
}

bool LoadTextGenome(std::string_view text, const std::string& file, const sim::GenomeBounds& bounds,
                    sim::Genome* out, std::vector<ConfigError>* errors) {
  pb::Genome message;
  gp::TextFormat::ParseInfoTree tree;
  if (!ParseTextProto(text, file, &message, &tree, errors)) return false;
  if (NoGeneSet(message, file, errors)) return false;
  const sim::Genome genome = ToGenome(message);
  bool ok = true;
  for (const sim::ConfigProblem& p : sim::Validate(genome, bounds)) {
    errors->push_back(LocateProblem(file, message, &tree, p));
    ok = false;
  }
  if (ok) *out = genome;
  return ok;
}

// An error about gene `gene` ("" = none) of a JSON genome, at its key if the
// key is written after `from` (the start of the genes), else at 1:1.
ConfigError JsonGeneError(std::string_view text, const std::string& file, size_t from,
                          const std::string& prefix, const std::string& gene, std::string message) {
  TextPosition where{1, 1};
  if (!gene.empty()) {
    const size_t key = FindJsonKey(text, gene, from);
    if (key != std::string_view::npos) {
      where = PositionOfOffset(text, key);
    } else {
      message += " (the default value: the gene is not written in the file)";
    }
  }
  return {file, where.line, where.column, gene.empty() ? "" : prefix + gene, std::move(message)};
}

// The JSON parser names the field in front of its message: "psss: Cannot find
// field." or "(pss): invalid value ...". Splits that into gene and reason.
void SplitJsonFieldMessage(const std::string& status_message, std::string* gene,
                           std::string* reason) {
  gene->clear();
  *reason = status_message;
  const size_t colon = status_message.find(": ");
  if (colon == std::string::npos) return;
  std::string name = status_message.substr(0, colon);
  if (name.size() >= 2 && name.front() == '(' && name.back() == ')') {
    name = name.substr(1, name.size() - 2);
  }
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos) {
    return;
  }
  *gene = name;
  *reason = status_message.substr(colon + 2);
  if (*reason == "Cannot find field.") {
    std::string names;
    for (const sim::GeneInfo& g : sim::kGenes)
      names.append(names.empty() ? "" : ", ").append(g.name);
    *reason = "unknown gene (the genes are " + names + ", or usv_degrees for USV in degrees)";
  }
}

bool LoadJsonGenome(std::string_view text, const std::string& file, const sim::GenomeBounds& bounds,
                    sim::Genome* out, std::vector<ConfigError>* errors) {
  // First as a free-form object, to tell {"genome": {...}, ...} from bare genes.
  gp::Struct document;
  gp::util::Status status =
      gp::util::JsonStringToMessage(gp::StringPiece(text.data(), text.size()), &document);
  if (!status.ok()) {
    std::string reason;
    TextPosition where = JsonErrorPosition(text, std::string(status.message()), &reason);
    if (where.line == 0) where = {1, 1};
    if (reason.rfind(": ", 0) == 0) reason.erase(0, 2);  // an empty field path in front
    errors->push_back({file, where.line, where.column, "", reason});
    return false;
  }
  const gp::Struct* genes = &document;
  std::string prefix;
  size_t from = 0;
  if (const auto wrapped = document.fields().find("genome"); wrapped != document.fields().end()) {
    if (wrapped->second.kind_case() != gp::Value::kStructValue) {
      const size_t key = FindJsonKey(text, "genome");
      const TextPosition where = PositionOfOffset(text, key == std::string_view::npos ? 0 : key);
      errors->push_back({file, where.line, where.column, "genome",
                         "must be an object of genes, e.g. {\"pss\": 0.5, ...}"});
      return false;
    }
    genes = &wrapped->second.struct_value();
    prefix = "genome.";
    from = FindJsonKey(text, "genome");
  }

  // USV may be given in degrees, as best.json also writes it beside the
  // genome and ARGoS reads it: "usv_degrees".
  gp::Struct strict = *genes;
  bool has_degrees = false;
  double usv_degrees = 0.0;
  if (const auto d = strict.fields().find("usv_degrees"); d != strict.fields().end()) {
    const size_t key = FindJsonKey(text, "usv_degrees");
    const TextPosition where = PositionOfOffset(text, key == std::string_view::npos ? 0 : key);
    if (d->second.kind_case() != gp::Value::kNumberValue) {
      errors->push_back({file, where.line, where.column, prefix + "usv_degrees",
                         "must be a number (USV in degrees)"});
      return false;
    }
    if (strict.fields().count("usv") > 0) {
      errors->push_back({file, where.line, where.column, prefix + "usv_degrees",
                         "give USV once: usv (rad) or usv_degrees, not both"});
      return false;
    }
    has_degrees = true;
    usv_degrees = d->second.number_value();
    strict.mutable_fields()->erase("usv_degrees");
  }
  // Then the genes strictly, through the Genome message's own JSON mapping.
  std::string genes_json;
  status = gp::util::MessageToJsonString(strict, &genes_json);
  pb::Genome message;
  if (status.ok()) status = gp::util::JsonStringToMessage(genes_json, &message);
  if (status.ok() && has_degrees) message.set_usv(ArgosToGene(sim::GeneIndex("usv"), usv_degrees));
  if (!status.ok()) {
    std::string gene;
    std::string reason;
    SplitJsonFieldMessage(std::string(status.message()), &gene, &reason);
    errors->push_back(JsonGeneError(text, file, from, prefix, gene, reason));
    return false;
  }
  if (NoGeneSet(message, file, errors)) return false;
  const sim::Genome genome = ToGenome(message);
  bool ok = true;
  for (const sim::ConfigProblem& p : sim::Validate(genome, bounds)) {
    errors->push_back(JsonGeneError(text, file, from, prefix, p.field, p.message));
    ok = false;
  }
  if (ok) *out = genome;
  return ok;
}

// The first <CPFA>/<MPFA> element of an ARGoS experiment file or fragment.
bool LoadArgosGenome(std::string_view text, const std::string& file,
                     const sim::GenomeBounds& bounds, sim::Genome* out,
                     std::vector<ConfigError>* errors) {
  double genes[sim::kGenomeSize];
  std::string why;
  int line = 0;
  if (!ParseArgosGenome(text, genes, &why, &line)) {
    errors->push_back({file, line, 0, "", why});
    return false;
  }
  const sim::Genome genome{genes[0], genes[1], genes[2], genes[3], genes[4], genes[5], genes[6]};
  bool ok = true;
  for (const sim::ConfigProblem& p : sim::Validate(genome, bounds)) {
    const int index = sim::GeneIndex(p.field.c_str());
    const std::string attribute = index >= 0 ? sim::kGenes[index].argos_attribute : p.field;
    errors->push_back({file, 0, 0, p.field, attribute + ": " + p.message});
    ok = false;
  }
  if (ok) *out = genome;
  return ok;
}

bool StartsWithAngle(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && text[first] == '<';
}

}  // namespace

bool LoadGenomeText(std::string_view text, const std::string& display_name,
                    const sim::GenomeBounds& bounds, sim::Genome* out,
                    std::vector<ConfigError>* errors) {
  // A text proto of Genome starts with a field name or a comment, never '{'
  // or '<'.
  if (StartsWithAngle(text)) return LoadArgosGenome(text, display_name, bounds, out, errors);
  return StartsWithBrace(text) ? LoadJsonGenome(text, display_name, bounds, out, errors)
                               : LoadTextGenome(text, display_name, bounds, out, errors);
}

std::vector<std::string> GenesLeftOut(std::string_view text) {
  std::vector<std::string> missing;
  if (StartsWithAngle(text)) return missing;  // an ARGoS element names every gene
  std::vector<bool> given(sim::kGenomeSize, false);
  if (StartsWithBrace(text)) {
    gp::Struct document;
    if (!gp::util::JsonStringToMessage(gp::StringPiece(text.data(), text.size()), &document).ok()) {
      return missing;
    }
    const gp::Struct* genes = &document;
    if (const auto w = document.fields().find("genome");
        w != document.fields().end() && w->second.kind_case() == gp::Value::kStructValue) {
      genes = &w->second.struct_value();
    }
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      given[static_cast<size_t>(i)] = genes->fields().count(sim::kGenes[i].name) > 0;
    }
    if (genes->fields().count("usv_degrees") > 0)
      given[static_cast<size_t>(sim::GeneIndex("usv"))] = true;
  } else {
    pb::Genome message;
    if (!gp::TextFormat::ParseFromString(std::string(text), &message)) return missing;
    const gp::Reflection* r = message.GetReflection();
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      const gp::FieldDescriptor* f = message.GetDescriptor()->FindFieldByName(sim::kGenes[i].name);
      given[static_cast<size_t>(i)] = f != nullptr && r->HasField(message, f);
    }
  }
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    if (!given[static_cast<size_t>(i)]) missing.push_back(sim::kGenes[i].name);
  }
  return missing;
}

bool LoadGenomeFile(const std::string& path, const sim::GenomeBounds& bounds, sim::Genome* out,
                    std::vector<ConfigError>* errors) {
  // A run directory given for its best genome.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec) &&
      std::filesystem::exists(std::filesystem::path(path) / "best.json", ec)) {
    errors->push_back({path, 0, 0, "",
                       "is a run directory, not a genome file: did you mean " +
                           (std::filesystem::path(path) / "best.json").string() + "?"});
    return false;
  }
  std::string text;
  if (!ReadTextFile(path, &text, errors)) return false;
  return LoadGenomeText(text, path, bounds, out, errors);
}

bool LoadGenomeFile(const std::string& path, sim::Genome* out, std::vector<ConfigError>* errors) {
  return LoadGenomeFile(path, sim::GenomeBounds{}, out, errors);
}

}  // namespace forage::proto
