#include "forage/proto/argos_element.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "forage/common/decimal.h"

namespace forage::proto {

namespace {

int LineOf(std::string_view text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

}  // namespace

double ArgosToGene(int index, double argos_value) {
  const double scale = sim::kGenes[index].argos_scale;
  return scale == 1.0 ? argos_value
                      : static_cast<double>(static_cast<long double>(argos_value) / scale);
}

// A scaled gene (USV in degrees) cannot always be written as a double that
// converts back exactly (the degrees' doubles are sparser than the radians'),
// so its text carries a few more digits and is read in extended precision.
double ArgosTextToGene(int index, const std::string& text, bool* ok) {
  const double scale = sim::kGenes[index].argos_scale;
  char* end = nullptr;
  if (scale == 1.0) {
    double v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    *ok = r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(v);
    return v;
  }
  const long double v = std::strtold(text.c_str(), &end);
  *ok = !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
  return static_cast<double>(v / static_cast<long double>(scale));
}

std::string GeneToArgos(int index, double value) {
  const double scale = sim::kGenes[index].argos_scale;
  if (scale == 1.0) return common::ShortestDecimal(value);
  const long double scaled = static_cast<long double>(value) * static_cast<long double>(scale);
  for (int digits = 17; digits <= 36; ++digits) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*Lg", digits, scaled);
    bool ok = false;
    if (ArgosTextToGene(index, buffer, &ok) == value && ok) return buffer;
  }
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.40Lg", scaled);
  return buffer;
}

std::string ArgosGeneAttributes(const double (&genes)[sim::kGenomeSize]) {
  std::string out;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    out +=
        std::string(" ") + sim::kGenes[i].argos_attribute + "=\"" + GeneToArgos(i, genes[i]) + "\"";
  }
  return out;
}

bool ParseArgosGenome(std::string_view xml, double (&genes)[sim::kGenomeSize], std::string* error,
                      int* line) {
  *line = 0;
  // The first element named CPFA or MPFA outside comments.
  size_t start = std::string_view::npos;
  for (size_t at = 0; at < xml.size();) {
    const size_t lt = xml.find('<', at);
    if (lt == std::string_view::npos) break;
    if (xml.substr(lt, 4) == "<!--") {
      const size_t end = xml.find("-->", lt + 4);
      if (end == std::string_view::npos) break;
      at = end + 3;
      continue;
    }
    for (const char* name : {"CPFA", "MPFA"}) {
      const std::string_view n(name);
      if (xml.substr(lt + 1, n.size()) == n && lt + 1 + n.size() < xml.size()) {
        const char next = xml[lt + 1 + n.size()];
        if (next == ' ' || next == '\t' || next == '\r' || next == '\n' || next == '/' ||
            next == '>') {
          start = lt + 1 + n.size();
        }
      }
    }
    if (start != std::string_view::npos) break;
    at = lt + 1;
  }
  if (start == std::string_view::npos) {
    *error = "no <CPFA> or <MPFA> element";
    return false;
  }
  const size_t end = xml.find('>', start);
  if (end == std::string_view::npos) {
    *line = LineOf(xml, start);
    *error = "the element is not closed";
    return false;
  }
  // Attributes: name = "value" or name = 'value'.
  std::map<std::string, std::pair<std::string, size_t>> attributes;
  for (size_t at = start; at < end;) {
    while (at < end && std::isspace(static_cast<unsigned char>(xml[at]))) ++at;
    if (at >= end || xml[at] == '/') break;
    const size_t name_begin = at;
    while (at < end && xml[at] != '=' && !std::isspace(static_cast<unsigned char>(xml[at]))) ++at;
    const std::string name(xml.substr(name_begin, at - name_begin));
    while (at < end && std::isspace(static_cast<unsigned char>(xml[at]))) ++at;
    if (at >= end || xml[at] != '=') {
      *line = LineOf(xml, name_begin);
      *error = "attribute " + name + " has no value";
      return false;
    }
    ++at;
    while (at < end && std::isspace(static_cast<unsigned char>(xml[at]))) ++at;
    const char quote = at < end ? xml[at] : '\0';
    const size_t close = (quote == '"' || quote == '\'') ? xml.find(quote, at + 1) : end;
    if (close == std::string_view::npos || close > end) {
      *line = LineOf(xml, name_begin);
      *error = "attribute " + name + " has no quoted value";
      return false;
    }
    if (attributes.count(name)) {
      *line = LineOf(xml, name_begin);
      *error = "attribute " + name + " is given twice";
      return false;
    }
    attributes[name] = {std::string(xml.substr(at + 1, close - at - 1)), name_begin};
    at = close + 1;
  }
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const char* name = sim::kGenes[i].argos_attribute;
    auto it = attributes.find(name);
    if (it == attributes.end()) {
      *line = LineOf(xml, start);
      *error = std::string("the element has no ") + name + " attribute";
      return false;
    }
    const std::string& raw = it->second.first;
    const size_t b = raw.find_first_not_of(" \t");
    const size_t e = raw.find_last_not_of(" \t");
    const std::string text = b == std::string::npos ? "" : raw.substr(b, e - b + 1);
    bool ok = false;
    const double v = ArgosTextToGene(i, text, &ok);
    if (!ok) {
      *line = LineOf(xml, it->second.second);
      *error = std::string(name) + "=\"" + raw + "\" is not a number";
      return false;
    }
    genes[i] = v;
  }
  return true;
}

}  // namespace forage::proto
