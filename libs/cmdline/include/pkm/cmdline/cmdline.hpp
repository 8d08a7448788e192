#pragma once
// The one command-line parser of pkm, the services and bench_stack: CLI11 set up the house way.
//
// A program (or one of pkm's subcommands) is a CLI::App made by program() / subcommand(); its
// options are declared on it with value() / flag() / positional() and CLI11's own modifiers
// (->envname(), ->check(), ->required(), ->default_str(), ->group()); its --help is generated
// from those declarations by help(): usage line, one-line summary, prose, then the options
// aligned and wrapped at 100 columns, each with its default and environment variable:
//
//   usage: pkm-estimator --config FILE [options]
//   G~ state estimator: ...
//
//   options:
//     --domain N             DDS domain id 0..232 (default $PKM_DDS_DOMAIN, else 0)
//     -h, --help             this help
//
// parse() reads the words after the program's name; any problem is one UsageError in the
// house's wording (the caller prints it as "NAME: WHAT (see NAME --help)", exit code 2):
//   unknown option '--x'            an option nobody declared
//   unexpected argument 'x'         a word no positional takes
//   option --x needs a value        a value option last, or followed by another option
//   option --x takes no value       --flag=value
//   --x: 'v' is not ...             a validator's refusal (VAR: 'v' ... when it came from $VAR)
//   missing required option --x V   a required option absent (and not in its variable)
// A repeated option: the last wins. --key=value is --key value. --help / -h anywhere wins over
// everything else (helpWanted(), asked before parse()), so a help never fails on a bad value.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace pkm::cmdline {

/// A usage error: one line, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The column where option descriptions start, and the width help is wrapped to.
inline constexpr std::size_t kOptionColumn = 25;
inline constexpr std::size_t kWidth = 100;

/// Sets `app` up as a program named `name` ("pkm-estimator", "pkm track"): the house help
/// layout, no CLI11 help flag (helpWanted()), the last of a repeat wins, unknown words kept
/// for parse()'s one-line errors. summary: one line (also what a parent's help lists).
/// prose: printed as written after the summary (wrap it at 100 columns yourself). synopsis:
/// the words after the name in the usage line; empty: generated from the positionals and the
/// required options, then "[options]".
void setUp(CLI::App& app, const std::string& name, const std::string& summary,
           const std::string& prose = "", const std::string& synopsis = "");

/// A subcommand of `parent` set up as setUp() does, named "<parent name> <name>" in its help.
CLI::App* subcommand(CLI::App& parent, const std::string& name, const std::string& summary,
                     const std::string& prose = "", const std::string& synopsis = "");

/// Sets a program's prose / synopsis after the fact (a subcommand declared in another file).
void setProse(CLI::App& app, const std::string& prose);
void setSynopsis(CLI::App& app, const std::string& synopsis);

/// --name VALUE: one value (a string; check it with ->check()); value_name is how the help
/// shows it ("FILE", "N", "X,Y").
CLI::Option* value(CLI::App& app, const std::string& name, const std::string& value_name,
                   const std::string& help);
/// The same, bound to `target` (CLI11 converts after the validators have passed).
template <typename T>
CLI::Option* value(CLI::App& app, const std::string& name, T& target, const std::string& value_name,
                   const std::string& help) {
  return app.add_option("--" + name, target, help)->type_name(value_name)->allow_extra_args(false);
}
/// --name: a switch without a value (--name=x is an error).
CLI::Option* flag(CLI::App& app, const std::string& name, const std::string& help);
/// The same, bound to `target`.
CLI::Option* flag(CLI::App& app, const std::string& name, bool& target, const std::string& help);
/// A positional word (`pkm launch sim`): value_name is how the usage shows it.
CLI::Option* positional(CLI::App& app, const std::string& name, const std::string& value_name,
                        const std::string& help);

/// --help or -h among args.
bool helpWanted(const std::vector<std::string>& args);

/// The generated help of app (see the top of this file); for a program with subcommands, the
/// list of its commands with their summaries.
std::string help(const CLI::App& app);

/// Parses args (the words after the program's name) into app, or throws one UsageError.
void parse(CLI::App& app, const std::vector<std::string>& args);
void parse(CLI::App& app, int argc, const char* const* argv);

/// Where an option's value came from, as a message names it: "--name" when args (what parse()
/// read) has it, else its environment variable (opt's envname; "--name" without one).
std::string sourceOf(const CLI::Option& opt, const std::vector<std::string>& args);

/// The subcommand of app that parse() selected, or nullptr.
CLI::App* selected(const CLI::App& app);

/// Validators whose refusal reads "'v' is not <what>".
/// An integer in [lo, hi].
CLI::Validator integerIn(long long lo, long long hi, const std::string& what);
/// A finite number in [lo, hi].
CLI::Validator numberIn(double lo, double hi, const std::string& what);
/// One of the words in `words` ("loop or lockstep").
CLI::Validator oneOf(const std::vector<std::string>& words, const std::string& what);

/// text wrapped at `width` columns, continuation lines indented by `indent`; the first line
/// is `first` columns in already.
std::string wrap(const std::string& text, std::size_t indent, std::size_t first,
                 std::size_t width = kWidth);

}  // namespace pkm::cmdline
