// What a loader reports about an input file: one problem, with the file,
// the place in its text and the field's dotted path (config_loader.h loads
// configs and genomes into them). A value type; thread-safe.
#ifndef FORAGE_PROTO_CONFIG_ERROR_H_
#define FORAGE_PROTO_CONFIG_ERROR_H_

#include <string>
#include <vector>

namespace forage::proto {

// One problem with an input file.
struct ConfigError {
  std::string file;  // the path or display name the caller gave
  // 1-based position of the offending text. For a field that is not written in
  // the file (its default is at fault) this is the innermost enclosing message
  // that is written, or 1:1 (the top-level message). line = 0 when the problem
  // has no place in a text (a file that cannot be read, a message that did not
  // come from text); column = 0 when only the line is known.
  int line = 0;
  int column = 0;
  // Dotted field path from the top-level message: "robots",
  // "model.robot_radius", "nest_positions[2]", "genome.pss", "ga.bounds.pss_upper".
  // Empty when the problem is not about one field (e.g. a syntax error between fields).
  std::string field;
  std::string message;

  // "FILE:LINE:COL: field 'robots': must be at least 1 (got 0)"; the parts that
  // are unknown (line, column, field) are left out.
  std::string ToString() const;
};

// ToString() of each error, one per line.
std::string FormatErrors(const std::vector<ConfigError>& errors);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_CONFIG_ERROR_H_
