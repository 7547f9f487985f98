// The command lines of the forage binaries, on CLI11: --help and -h for every
// binary and subcommand with each flag's meaning and default, "did you mean"
// for a mistyped command or flag, the shared exit codes, a full help for man
// pages (--help-all) and a generated bash completion (--bash-completion).
//
// Usage: build a CLI::App with NewApp(), add subcommands and options (bound to
// variables, so that their defaults are shown), then call Parse(). Not
// thread-safe; call from main().
#ifndef FORAGE_COMMON_CLI_H_
#define FORAGE_COMMON_CLI_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace forage::cli {

// What a binary's man page says beyond its commands and options (the exit
// status, the same for every binary, is added).
struct ManSections {
  std::string name_line;  // after "PROGRAM - ": what it is, in a few words
  std::vector<std::pair<std::string, std::string>> examples;     // command, what it does
  std::vector<std::pair<std::string, std::string>> files;        // path, what it holds
  std::vector<std::pair<std::string, std::string>> environment;  // variable, its effect
  std::vector<std::string> see_also;                             // "forage-sim(1)", a doc path
};

// A top-level app for `program` (e.g. "forage-master") that shows every
// option's default in its help, answers --version with `version`,
// --man-page with its man page (roff, with `man`'s sections) and
// --bash-completion with its completion script, and lets Parse() report
// unknown arguments itself.
std::unique_ptr<CLI::App> NewApp(const std::string& program, const std::string& description,
                                 const std::string& version, const ManSections& man = {});

// The help's label of an option that takes a value: a placeholder (N, X,
// VALUE, {a,b}) with its default and range, instead of CLI11's type tags
// ("INT:UINT:INT in [1 - 100000]").
class Formatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override;
};

// The man page of `app` in roff: NAME, SYNOPSIS, DESCRIPTION, COMMANDS
// (each with its options), OPTIONS, EXAMPLES, EXIT STATUS, FILES,
// ENVIRONMENT, SEE ALSO.
std::string ManPage(const CLI::App& app, const ManSections& man, const std::string& version);

// Words the bash completion offers after `option` besides the values of its
// IsMember check: for --set, "FIELD=" paths, and "FIELD=VALUE" for the values
// of a field (offered after "FIELD="). Call while building the app.
void SetCompletionWords(CLI::Option* option, std::vector<std::string> words);

// A subcommand of `app` with the same conventions.
CLI::App* AddCommand(CLI::App& app, const std::string& name, const std::string& description);

// An option taking an unsigned integer whose default comes from elsewhere
// (e.g. a config's seed): when the command line gives it, it is stored in
// *value and *given is set. Returns the option, for default_str() and checks.
CLI::Option* AddOptionalUint(CLI::App* cmd, const std::string& name, uint64_t* value, bool* given,
                             const std::string& description);

// A check for a ZeroMQ endpoint option: a tcp:// endpoint needs a host and a
// port within 1-65535 ("*" or 0, any free port, only where `wildcard_port`);
// other transports (ipc://, inproc://) pass unchanged. ZeroMQ itself would
// take port 99999 as 34463.
CLI::Validator Endpoint(bool wildcard_port);

// A check for an unsigned integer option: decimal digits only, within
// uint64_t (CLI11 alone reads -1 as 18446744073709551615).
CLI::Validator UnsignedDecimal();

// Parses argv into `app`. Returns -1 when the program should go on to run the
// chosen command; otherwise the exit code to return at once: kExitOk after
// --help, --help-all, --version or --bash-completion (printed to stdout);
// kExitBadInput after a parse error, printed to stderr as "PROGRAM: message"
// with a "did you mean" when a command or flag looks mistyped and a pointer
// to the command's --help.
int Parse(CLI::App& app, int argc, char** argv);

// The candidate nearest to `word` by edit distance, if it is near enough to
// be a typo (at most 2 edits, and fewer than half the word); else "".
std::string ClosestMatch(const std::string& word, const std::vector<std::string>& candidates);

// A bash completion script for `app`: its subcommands, each command's long
// flags, and the values of options that take one of a list.
std::string BashCompletion(const CLI::App& app);

}  // namespace forage::cli

#endif  // FORAGE_COMMON_CLI_H_
