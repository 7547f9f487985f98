#include "forage/common/cli.h"

#include <algorithm>
#include <charconv>
#include <iostream>
#include <sstream>

#include "forage/common/exit_codes.h"

namespace forage::cli {

namespace {

// Edits (insert, delete, substitute, swap two neighbours) from a to b.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

// The app's subcommand names.
std::vector<std::string> CommandNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  return names;
}

// The long names ("--trials") of `app`'s options, help and version included.
std::vector<std::string> FlagNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
  }
  return names;
}

// "PROGRAM [COMMAND]" of `app`, for messages.
std::string PathOf(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* p = app.get_parent(); p != nullptr; p = p->get_parent()) {
    path = p->get_name() + " " + path;
  }
  return path;
}

int BadInput(const CLI::App& where, const std::string& message) {
  const CLI::App* root = &where;
  while (root->get_parent() != nullptr) root = root->get_parent();
  std::cerr << root->get_name() << ": " << message << "\n"
            << "Run '" << PathOf(where) << " --help' for the usage.\n";
  return kExitBadInput;
}

// The deepest subcommand the command line chose.
const CLI::App* Chosen(const CLI::App& app) {
  const CLI::App* at = &app;
  for (;;) {
    const std::vector<CLI::App*> subs = at->get_subcommands();
    if (subs.empty()) return at;
    at = subs.front();
  }
}

// Reports arguments that were left over (allow_extras) as an unknown flag or
// an unexpected argument, with a suggestion.
int ReportExtras(const CLI::App& app) {
  const CLI::App* chosen = Chosen(app);
  for (const CLI::App* at = chosen; at != nullptr; at = at->get_parent()) {
    for (const std::string& extra : at->remaining()) {
      if (extra.size() > 1 && extra[0] == '-') {
        const std::string flag = extra.substr(0, extra.find('='));
        const std::string near = ClosestMatch(flag, FlagNames(*chosen));
        return BadInput(*chosen, "unknown flag " + flag +
                                     (near.empty() ? "" : " (did you mean " + near + "?)"));
      }
      return BadInput(*chosen, "unexpected argument '" + extra + "'");
    }
  }
  return -1;
}

}  // namespace

std::unique_ptr<CLI::App> NewApp(const std::string& program, const std::string& description,
                                 const std::string& version, const ManSections& man) {
  auto app = std::make_unique<CLI::App>(description, program);
  app->formatter(std::make_shared<Formatter>());
  app->set_version_flag("--version", version, "Print the build id and exit");
  app->set_help_flag("-h,--help", "Print this help and exit");
  app->set_help_all_flag("--help-all", "Print the help of every command and exit");
  app->add_flag_callback(
      "--bash-completion",
      [a = app.get()] {
        std::cout << BashCompletion(*a);
        throw CLI::Success();
      },
      "Print a bash completion script and exit");
  app->get_option("--bash-completion")->group("");  // hidden
  app->add_flag_callback(
         "--man-page",
         [a = app.get(), man, version] {
           std::cout << ManPage(*a, man, version);
           throw CLI::Success();
         },
         "Print the man page (roff) and exit")
      ->group("");  // hidden
  app->option_defaults()->always_capture_default();
  app->allow_extras();
  app->get_formatter()->column_width(34);
  return app;
}

CLI::App* AddCommand(CLI::App& app, const std::string& name, const std::string& description) {
  CLI::App* sub = app.add_subcommand(name, description);
  sub->allow_extras();
  sub->option_defaults()->always_capture_default();
  return sub;
}

CLI::Option* AddOptionalUint(CLI::App* cmd, const std::string& name, uint64_t* value, bool* given,
                             const std::string& description) {
  return cmd
      ->add_option_function<uint64_t>(
          name,
          [value, given](const uint64_t& v) {
            *value = v;
            *given = true;
          },
          description)
      ->check(UnsignedDecimal());
}

CLI::Validator UnsignedDecimal() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, ec] = std::from_chars(text.data(), end, value);
        if (text.empty() || stop != end || ec == std::errc::invalid_argument) {
          return "'" + text + "' is not an unsigned decimal integer";
        }
        if (ec == std::errc::result_out_of_range) {
          return "'" + text + "' is larger than 18446744073709551615";
        }
        return "";
      },
      "UINT");
}

CLI::Validator Endpoint(bool wildcard_port) {
  return CLI::Validator(
      [wildcard_port](std::string& text) -> std::string {
        const std::string scheme = "tcp://";
        if (text.rfind(scheme, 0) != 0) {
          return text.find("://") == std::string::npos
                     ? "'" + text + "' is not an endpoint (e.g. tcp://HOST:PORT)"
                     : "";
        }
        const size_t colon = text.rfind(':');
        const std::string host = text.substr(scheme.size(), colon - scheme.size());
        const std::string port = text.substr(colon + 1);
        if (colon < scheme.size() || host.empty()) {
          return "'" + text + "' needs a host and a port, tcp://HOST:PORT";
        }
        if (port == "*") {
          return wildcard_port ? "" : "'" + text + "': give the port the master listens on";
        }
        int value = 0;
        const auto [stop, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
        const int lowest = wildcard_port ? 0 : 1;  // to bind, 0 is any free port, as *
        if (port.empty() || stop != port.data() + port.size() || ec != std::errc() ||
            value < lowest || value > 65535) {
          return "'" + text + "': the port must be within 1-65535" +
                 (wildcard_port ? " (or * or 0, any free port)" : "");
        }
        return "";
      },
      "ENDPOINT");
}

int Parse(CLI::App& app, int argc, char** argv) {
  // A mistyped command: name it, rather than CLI11's "a subcommand is required".
  const std::vector<std::string> commands = CommandNames(app);
  if (argc > 1 && !commands.empty() && argv[1][0] != '-') {
    const std::string word = argv[1];
    if (word == "help") {
      std::cout << app.help();
      return kExitOk;
    }
    if (std::find(commands.begin(), commands.end(), word) == commands.end()) {
      const std::string near = ClosestMatch(word, commands);
      return BadInput(app, "unknown command '" + word + "'" +
                               (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::Success&) {  // --bash-completion or --man-page, already printed
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    // An unknown flag explains a missing required one ("--conect x"): name it first.
    if (const int code = ReportExtras(app); code >= 0) return code;
    // CLI11 names the option in its messages ("--trials: Value 0 not in range ...").
    return BadInput(*Chosen(app), e.what());
  }
  return ReportExtras(app);
}

std::string ClosestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = 3;  // at most 2 edits
  for (const std::string& c : candidates) {
    const size_t d = EditDistance(word, c);
    if (d < best_distance && 2 * d < std::max<size_t>(word.size(), 2)) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace forage::cli
