#include "pkm/cmdline/cmdline.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pkm::cmdline {

namespace {

// The help of one program: CLI11 asks its formatter, and each program has its own, holding
// what CLI::App has no place for (the name as printed, the prose, the synopsis).
class HouseFormatter : public CLI::FormatterBase {
 public:
  HouseFormatter(std::string name, std::string prose, std::string synopsis)
      : name_(std::move(name)), prose_(std::move(prose)), synopsis_(std::move(synopsis)) {}

  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const override;

  std::string name_;
  std::string prose_;
  std::string synopsis_;
};

bool isFlag(const CLI::Option* opt) {
  return opt->get_expected_max() == 0;  // a flag takes no value
}

// "--config FILE", "--json", "sim|hw".
std::string leftColumn(const CLI::Option* opt) {
  if (opt->get_positional()) return opt->get_type_name();
  std::string s = opt->get_name();
  if (!isFlag(opt) && !opt->get_type_name().empty()) s += " " + opt->get_type_name();
  return s;
}

std::string describe(const CLI::Option* opt) {
  std::string text = opt->get_description();
  const std::string env = opt->get_envname();
  const std::string def = opt->get_default_str();
  if (!env.empty() && !def.empty()) {
    text += " (default $" + env + ", else " + def + ")";
  } else if (!env.empty()) {
    text += " (default $" + env + ")";
  } else if (!def.empty()) {
    text += " (default " + def + ")";
  }
  if (opt->get_required()) text += " (required)";
  return text;
}

void optionLine(std::string& out, const std::string& left, const std::string& text) {
  std::string line = "  " + left;
  if (line.size() + 1 > kOptionColumn) {
    out += line + "\n" + std::string(kOptionColumn, ' ');
  } else {
    out += line + std::string(kOptionColumn - line.size(), ' ');
  }
  out += wrap(text, kOptionColumn, kOptionColumn) + "\n";
}

std::string generatedSynopsis(const CLI::App* app) {
  std::string s;
  for (const CLI::Option* opt : app->get_options()) {
    if (opt->get_positional())
      s += (opt->get_required() ? "" : "[") + opt->get_type_name() +
           (opt->get_required() ? " " : "] ");
  }
  for (const CLI::Option* opt : app->get_options()) {
    if (!opt->get_positional() && opt->get_required()) s += leftColumn(opt) + " ";
  }
  return s + "[options]";
}

std::string HouseFormatter::make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const {
  std::string out =
      "usage: " + name_ + " " + (synopsis_.empty() ? generatedSynopsis(app) : synopsis_) + "\n";
  if (!app->get_description().empty()) out += app->get_description() + "\n";
  if (!prose_.empty()) {
    out += "\n" + prose_;
    if (out.back() != '\n') out += "\n";
  }
  const auto subs = app->get_subcommands([](const CLI::App*) { return true; });
  if (!subs.empty()) {
    out += "\ncommands:\n";
    for (const CLI::App* sub : subs) {
      const std::string& n = sub->get_name();
      out += "  " + n + std::string(n.size() < 12 ? 12 - n.size() : 1, ' ') +
             sub->get_description() + "\n";
    }
  }
  // The options by group, in the order their groups first appear; then this help.
  std::vector<std::string> groups;
  for (const CLI::Option* opt : app->get_options()) {
    if (std::find(groups.begin(), groups.end(), opt->get_group()) == groups.end()) {
      groups.push_back(opt->get_group());
    }
  }
  for (const std::string& group : groups) {
    std::string title = group == "Options" ? "options" : group;
    out += "\n" + title + ":\n";
    for (const CLI::Option* opt : app->get_options()) {
      if (opt->get_group() == group) optionLine(out, leftColumn(opt), describe(opt));
    }
    if (group == groups.front()) optionLine(out, "-h, --help", "this help");
  }
  return out;
}

HouseFormatter& formatterOf(CLI::App& app) {
  auto* f = dynamic_cast<HouseFormatter*>(app.get_formatter().get());
  if (f == nullptr) throw std::logic_error("cmdline: " + app.get_name() + " was not set up");
  return *f;
}

// Where an option is in args: "--key" or "--key=..." (not the value of another option, which
// cannot start with "--").
bool onCommandLine(const std::vector<std::string>& args, const std::string& name) {
  for (const std::string& a : args) {
    if (a == name || a.rfind(name + "=", 0) == 0) return true;
  }
  return false;
}

// The program args are for: app, or its subcommand that args name first.
const CLI::App& commandOf(const CLI::App& app, const std::vector<std::string>& args) {
  if (args.empty()) return app;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == args.front()) return *sub;
  }
  return app;
}

// The option called `name` ("--domain", "domain" for a flag's override error, "TOPIC").
const CLI::Option* findOption(const CLI::App& app, const std::string& name) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->get_name() == name || opt->get_name() == "--" + name ||
        (opt->get_positional() && opt->get_type_name() == name)) {
      return opt;
    }
  }
  return nullptr;
}

}  // namespace

void setUp(CLI::App& app, const std::string& name, const std::string& summary,
           const std::string& prose, const std::string& synopsis) {
  app.description(summary);
  app.set_help_flag();  // help is helpWanted()'s, asked first
  app.allow_extras();
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.formatter(std::make_shared<HouseFormatter>(name, prose, synopsis));
}

CLI::App* subcommand(CLI::App& parent, const std::string& name, const std::string& summary,
                     const std::string& prose, const std::string& synopsis) {
  CLI::App* sub = parent.add_subcommand(name, summary);
  setUp(*sub, formatterOf(parent).name_ + " " + name, summary, prose, synopsis);
  return sub;
}

void setProse(CLI::App& app, const std::string& prose) {
  formatterOf(app).prose_ = prose;
}

void setSynopsis(CLI::App& app, const std::string& synopsis) {
  formatterOf(app).synopsis_ = synopsis;
}

CLI::Option* value(CLI::App& app, const std::string& name, const std::string& value_name,
                   const std::string& help) {
  return app.add_option("--" + name, help)->type_name(value_name)->allow_extra_args(false);
}

CLI::Option* flag(CLI::App& app, const std::string& name, const std::string& help) {
  // add_flag(name, help) would take help for the variable to store into: the description apart.
  return app.add_flag("--" + name)->description(help)->disable_flag_override();
}

CLI::Option* flag(CLI::App& app, const std::string& name, bool& target, const std::string& help) {
  return app.add_flag("--" + name, target, help)->disable_flag_override();
}

CLI::Option* positional(CLI::App& app, const std::string& name, const std::string& value_name,
                        const std::string& help) {
  return app.add_option(name, help)->type_name(value_name);
}

bool helpWanted(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

std::string help(const CLI::App& app) {
  return app.help();
}

std::string sourceOf(const CLI::Option& opt, const std::vector<std::string>& args) {
  if (opt.get_envname().empty() || onCommandLine(args, opt.get_name())) return opt.get_name();
  return opt.get_envname();
}

CLI::App* selected(const CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) return sub;  // the parsed ones
  return nullptr;
}

void parse(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
  const CLI::App& command = commandOf(app, args);
  try {
    app.parse(reversed);
  } catch (const CLI::ArgumentMismatch& e) {
    // "--key: 1 required TEXT missing", or "key was given a disallowed flag override".
    const std::string what = e.what();
    std::string name = what.substr(0, what.find_first_of(": "));
    while (!name.empty() && name.front() == '-') name.erase(0, 1);
    const CLI::Option* opt = findOption(command, name);
    throw UsageError("option --" + name +
                     (opt != nullptr && isFlag(opt) ? " takes no value" : " needs a value"));
  } catch (const CLI::ValidationError& e) {
    // "--key: 'v' is not ..."; from its variable when the option was not on the command line.
    const std::string what = e.what();
    const std::string name = what.substr(0, what.find(": "));
    const CLI::Option* opt = findOption(command, name);
    if (opt != nullptr && !opt->get_envname().empty() && !onCommandLine(args, name)) {
      throw UsageError(opt->get_envname() + what.substr(name.size()));
    }
    throw UsageError(what);
  } catch (const CLI::RequiredError& e) {
    const std::string what = e.what();  // "--config is required"
    const std::string name = what.substr(0, what.find(" is required"));
    const CLI::Option* opt = findOption(command, name);
    if (opt == nullptr) throw UsageError(what);
    throw UsageError(std::string(opt->get_positional() ? "missing " : "missing required option ") +
                     leftColumn(opt));
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  const std::vector<std::string> rest = app.remaining(true);
  if (!rest.empty()) {
    const std::string& a = rest.front();
    if (a.size() >= 2 && a[0] == '-' && a != "--") {
      throw UsageError("unknown option '" + a.substr(0, a.find('=')) + "'");
    }
    throw UsageError("unexpected argument '" + a + "'");
  }
}

void parse(CLI::App& app, int argc, const char* const* argv) {
  parse(app, std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
}

CLI::Validator integerIn(long long lo, long long hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& v) -> std::string {
        char* end = nullptr;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || n < lo || n > hi) return "'" + v + "' is not " + what;
        return "";
      },
      "");
}

CLI::Validator numberIn(double lo, double hi, const std::string& what) {
  return CLI::Validator(
      [lo, hi, what](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) {
          return "'" + v + "' is not " + what;
        }
        return "";
      },
      "");
}

CLI::Validator oneOf(const std::vector<std::string>& words, const std::string& what) {
  return CLI::Validator(
      [words, what](std::string& v) -> std::string {
        for (const std::string& w : words) {
          if (v == w) return "";
        }
        return "'" + v + "' is not " + what;
      },
      "");
}

std::string wrap(const std::string& text, std::size_t indent, std::size_t first,
                 std::size_t width) {
  std::string out;
  std::size_t column = first;
  std::istringstream lines(text);
  std::string line;
  bool first_line = true;
  while (std::getline(lines, line)) {  // an explicit newline starts a continuation line
    if (!first_line) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
    }
    first_line = false;
    std::istringstream words(line);
    std::string word;
    bool line_start = true;
    while (words >> word) {
      if (!line_start && column + 1 + word.size() > width) {
        out += "\n" + std::string(indent, ' ');
        column = indent;
        line_start = true;
      }
      if (!line_start) {
        out += ' ';
        ++column;
      }
      out += word;
      column += word.size();
      line_start = false;
    }
  }
  return out;
}

}  // namespace pkm::cmdline
