// What the forage binaries say about themselves besides parsing: the help's
// option labels, the man page (--man-page) and the bash completion
// (--bash-completion), all from the CLI11 app itself so that they always
// match it.
#include <algorithm>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "forage/common/cli.h"

namespace forage::cli {

namespace {

// Words to complete after an option, beyond the values its IsMember check
// lists (SetCompletionWords). Filled while the app is built, on main's thread.
std::map<const CLI::Option*, std::vector<std::string>>& CompletionWords() {
  static std::map<const CLI::Option*, std::vector<std::string>> words;
  return words;
}

// CLI11's type name of an option ("INT:UINT:INT in [1 - 100000]",
// "TEXT:{json,csv}") as a reader wants it: a placeholder ("N", "X", "VALUE",
// "{json,csv}", "ENDPOINT") and the range, if any ("1..100000").
void Label(const CLI::Option* opt, std::string* placeholder, std::string* range) {
  const std::string type = opt->get_type_name();
  static const std::regex members(R"(\{[^}]*\})");
  static const std::regex bounds(R"(in \[([^ \]]+) - ([^ \]]+)\])");
  std::smatch m;
  range->clear();
  if (std::regex_search(type, m, members)) {
    *placeholder = m.str(0);
    return;
  }
  if (std::regex_search(type, m, bounds)) *range = m.str(1) + ".." + m.str(2);
  const std::string first = type.substr(0, type.find(':'));
  if (first == "INT" || first == "UINT") {
    *placeholder = "N";
  } else if (first == "FLOAT") {
    *placeholder = "X";
  } else if (first == "TEXT" || first.empty()) {
    *placeholder = type.find("ENDPOINT") != std::string::npos ? "ENDPOINT" : "VALUE";
  } else {
    *placeholder = first;
  }
}

// roff text: backslashes and hyphens escaped, and no line that starts with a
// control character.
std::string Roff(const std::string& text) {
  std::string out;
  bool line_start = true;
  for (const char c : text) {
    if (line_start && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\') {
      out += "\\e";
    } else if (c == '-') {
      out += "\\-";
    } else {
      out += c;
    }
    line_start = c == '\n';
  }
  return out;
}

std::string OptionLine(const CLI::Option* opt) {
  std::string names;
  for (const std::string& s : opt->get_snames()) names += (names.empty() ? "-" : ", -") + s;
  for (const std::string& l : opt->get_lnames()) names += (names.empty() ? "--" : ", --") + l;
  if (names.empty()) names = opt->get_name();  // a positional
  std::string out = "\\fB" + Roff(names) + "\\fR";
  if (opt->get_type_size() != 0 && !opt->get_type_name().empty() && !opt->get_lnames().empty()) {
    std::string placeholder, range;
    Label(opt, &placeholder, &range);
    out += " \\fI" + Roff(placeholder) + "\\fR";
  }
  return out;
}

std::string OptionText(const CLI::Option* opt) {
  std::string text = opt->get_description();
  if (!text.empty() && text.back() != '.') text += '.';
  std::string placeholder, range;
  Label(opt, &placeholder, &range);
  if (opt->get_type_size() != 0 && !opt->get_type_name().empty()) {
    if (!range.empty()) text += " Within " + range + ".";
    if (opt->get_required()) {
      text += " Required.";
    } else if (!opt->get_default_str().empty()) {
      text += " Default: " + opt->get_default_str() + ".";
    }
  }
  return Roff(text);
}

void ManOptions(const CLI::App& app, std::ostringstream& out) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->get_group().empty()) continue;  // hidden
    out << ".TP\n" << OptionLine(opt) << "\n" << OptionText(opt) << "\n";
  }
}

void ManEntries(const char* heading, const std::vector<std::pair<std::string, std::string>>& list,
                std::ostringstream& out) {
  if (list.empty()) return;
  out << ".SH " << heading << "\n";
  for (const auto& [term, text] : list)
    out << ".TP\n\\fB" << Roff(term) << "\\fR\n" << Roff(text) << "\n";
}

}  // namespace

std::string Formatter::make_option_opts(const CLI::Option* opt) const {
  if (!opt->get_option_text().empty()) return " " + opt->get_option_text();
  std::string out;
  if (opt->get_type_size() != 0 && !opt->get_type_name().empty()) {
    std::string placeholder, range;
    Label(opt, &placeholder, &range);
    const bool positional = opt->get_lnames().empty() && opt->get_snames().empty();
    if (!positional) out += " " + placeholder;
    if (!opt->get_default_str().empty()) out += "=" + opt->get_default_str();
    if (!range.empty()) out += " (" + range + ")";
    if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) out += " ...";
    if (opt->get_required()) out += " REQUIRED";
  }
  return out;
}

void SetCompletionWords(CLI::Option* option, std::vector<std::string> words) {
  CompletionWords()[option] = std::move(words);
}

std::string ManPage(const CLI::App& app, const ManSections& man, const std::string& version) {
  std::string upper = app.get_name();
  std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
  std::ostringstream out;
  out << ".TH " << upper << " 1 \"\" \"" << Roff(version) << "\" \"User Commands\"\n";
  out << ".SH NAME\n" << Roff(app.get_name()) << " \\- " << Roff(man.name_line) << "\n";
  out << ".SH SYNOPSIS\n.B " << Roff(app.get_name()) << "\n";
  out << (app.get_subcommands({}).empty() ? "[\\fIOPTIONS\\fR]\n"
                                          : "\\fICOMMAND\\fR [\\fIOPTIONS\\fR]\n");
  out << ".SH DESCRIPTION\n" << Roff(app.get_description()) << "\n";
  if (!app.get_subcommands({}).empty()) {
    out << ".SH COMMANDS\n";
    for (const CLI::App* sub : app.get_subcommands({})) {
      std::string positionals;
      for (const CLI::Option* opt : sub->get_options()) {
        if (opt->get_lnames().empty() && opt->get_snames().empty()) {
          positionals += " " + opt->get_name();
        }
      }
      out << ".SS \"" << Roff(app.get_name() + " " + sub->get_name() + positionals)
          << " [OPTIONS]\"\n"
          << Roff(sub->get_description()) << "\n";
      ManOptions(*sub, out);
    }
  }
  out << ".SH OPTIONS\n";
  ManOptions(app, out);
  if (!man.examples.empty()) {
    out << ".SH EXAMPLES\n";
    for (const auto& [command, text] : man.examples) {
      out << ".PP\n" << Roff(text) << "\n.PP\n.RS\n.nf\n" << Roff(command) << "\n.fi\n.RE\n";
    }
  }
  ManEntries("EXIT STATUS",
             {{"0", "Done."},
              {"1", "A runtime failure, or interrupted (a run can be resumed)."},
              {"2",
               "Bad input: a command line, config, genome or file that is not valid; "
               "nothing was run or stored."}},
             out);
  ManEntries("FILES", man.files, out);
  ManEntries("ENVIRONMENT", man.environment, out);
  if (!man.see_also.empty()) {
    out << ".SH SEE ALSO\n";
    for (size_t i = 0; i < man.see_also.size(); ++i) {
      out << (i > 0 ? ",\n" : "") << Roff(man.see_also[i]);
    }
    out << "\n";
  }
  return out.str();
}

std::string BashCompletion(const CLI::App& app) {
  const std::string program = app.get_name();
  std::string fn = "_" + program;
  std::replace(fn.begin(), fn.end(), '-', '_');
  // The values each option takes, by its long name: its IsMember list and
  // the words registered for it.
  std::map<std::string, std::set<std::string>> values;
  std::vector<const CLI::App*> apps = {&app};
  for (const CLI::App* sub : app.get_subcommands({})) apps.push_back(sub);
  for (const CLI::App* a : apps) {
    for (const CLI::Option* opt : a->get_options()) {
      std::set<std::string> words;
      std::smatch m;
      const std::string type = opt->get_type_name();
      static const std::regex members(R"(\{([^}]*)\})");
      if (std::regex_search(type, m, members)) {
        std::stringstream list(m.str(1));
        for (std::string w; std::getline(list, w, ',');) words.insert(w);
      }
      if (auto it = CompletionWords().find(opt); it != CompletionWords().end()) {
        words.insert(it->second.begin(), it->second.end());
      }
      for (const std::string& l : opt->get_lnames()) {
        if (!words.empty()) values["--" + l].insert(words.begin(), words.end());
      }
    }
  }
  std::ostringstream out;
  out << "# bash completion for " << program << " (generated by " << program
      << " --bash-completion)\n";
  out << fn << "() {\n";
  out << "  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}"
         " command=${COMP_WORDS[1]}\n";
  out << "  local words\n";
  // An option's value: its choices (a --set FIELD=VALUE is split at '=' by
  // bash; the words after '=' are those registered as FIELD=VALUE).
  out << "  case \"$prev\" in\n";
  for (const auto& [flag, words] : values) {
    std::string list;
    for (const std::string& w : words) list += (list.empty() ? "" : " ") + w;
    out << "    " << flag << ") COMPREPLY=($(compgen -W \"" << list << "\" -- \"$cur\"))\n"
        << "      [[ ${COMPREPLY[0]} == *= ]] && compopt -o nospace\n"
        << "      return ;;\n";
  }
  out << "    =) local field=${COMP_WORDS[COMP_CWORD-2]} set=${COMP_WORDS[COMP_CWORD-3]}\n"
      << "      if [ \"$set\" = --set ]; then\n"
      << "        case \"$field\" in\n";
  if (auto it = values.find("--set"); it != values.end()) {
    std::map<std::string, std::string> by_field;
    for (const std::string& w : it->second) {
      const size_t eq = w.find('=');
      if (eq != std::string::npos && eq + 1 < w.size()) {
        by_field[w.substr(0, eq)] +=
            (by_field[w.substr(0, eq)].empty() ? "" : " ") + w.substr(eq + 1);
      }
    }
    for (const auto& [field, list] : by_field) {
      out << "          " << field << ") COMPREPLY=($(compgen -W \"" << list
          << "\" -- \"$cur\")); return ;;\n";
    }
  }
  out << "        esac\n      fi ;;\n";
  out << "  esac\n";
  out << "  case \"$command\" in\n";
  for (const CLI::App* sub : app.get_subcommands({})) {
    std::string flags;
    for (const CLI::Option* option : sub->get_options()) {
      if (option->get_group().empty()) continue;  // hidden
      for (const std::string& name : option->get_lnames()) {
        flags += (flags.empty() ? "--" : " --") + name;
      }
    }
    out << "    " << sub->get_name() << ") words=\"" << flags << "\" ;;\n";
  }
  std::string top;
  for (const CLI::App* sub : app.get_subcommands({})) top += sub->get_name() + " ";
  for (const CLI::Option* option : app.get_options()) {
    if (option->get_group().empty()) continue;  // hidden
    for (const std::string& name : option->get_lnames()) top += "--" + name + " ";
  }
  out << "    *) words=\"" << top << "\" ;;\n";
  out << "  esac\n";
  out << "  if [ \"$COMP_CWORD\" -eq 1 ] || [[ \"$cur\" == -* ]]; then\n";
  out << "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n";
  out << "  else\n";
  out << "    COMPREPLY=($(compgen -f -- \"$cur\"))\n";
  out << "  fi\n";
  out << "}\n";
  out << "complete -o filenames -F " << fn << " " << program << "\n";
  return out.str();
}

}  // namespace forage::cli
