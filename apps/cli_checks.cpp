// The command line's shared parts: the dispatch, the numeric checks, --quiet/--verbose and the
// message for a parse error.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/exit_codes.h"

namespace stepmap::apps {

namespace {

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

std::string in_quotes(const std::string& s) {
  return "'" + s + "'";
}

// A value's own check: "" when `input` is a finite number in [lo, hi] (or (lo, hi] when
// `open_lo`), else why not.
std::string check_finite(const std::string& input, double lo, double hi, bool open_lo,
                         const std::string& range) {
  double v = 0;
  if (!CLI::detail::lexical_cast(input, v)) return in_quotes(input) + " is not a number";
  if (!std::isfinite(v)) return in_quotes(input) + " is not a finite number";
  if (v < lo || v > hi || (open_lo && v == lo)) return in_quotes(input) + " is not " + range;
  return {};
}

bool is_number(const std::string& word) {
  char* end = nullptr;
  (void)std::strtod(word.c_str(), &end);
  return !word.empty() && end == word.c_str() + word.size();
}

}  // namespace

int Commands::run_parsed() const {
  for (const auto& [command, run] : commands_) {
    if (command->parsed()) return run();
  }
  return kExitUsage;
}

CLI::Validator finite_in(double lo, double hi) {
  const std::string range = "in [" + number_text(lo) + ", " + number_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& input) { return check_finite(input, lo, hi, false, range); },
      range);
}

CLI::Validator finite_positive(double hi) {
  const bool bounded = hi < std::numeric_limits<double>::max();
  const std::string range = bounded ? "in (0, " + number_text(hi) + "]" : "positive";
  return CLI::Validator(
      [hi, range](std::string& input) { return check_finite(input, 0.0, hi, true, range); }, range);
}

CLI::Validator finite_number() {
  constexpr double kMax = std::numeric_limits<double>::max();
  return CLI::Validator(
      [](std::string& input) { return check_finite(input, -kMax, kMax, false, "finite"); },
      "finite");
}

CLI::Validator whole_number(std::uint64_t min) {
  return CLI::Validator(
      [min](std::string& input) -> std::string {
        if (input.empty() || input.find_first_not_of("0123456789") != std::string::npos)
          return in_quotes(input) + " is not a whole number";
        errno = 0;
        const unsigned long long v = std::strtoull(input.c_str(), nullptr, 10);
        if (errno == ERANGE) return in_quotes(input) + " is too large";
        if (v < min) return in_quotes(input) + " is less than " + std::to_string(min);
        return {};
      },
      min > 0 ? ">= " + std::to_string(min) : std::string());
}

void add_log_flags(CLI::App& app, LogFlags& flags) {
  app.add_flag("--quiet", flags.quiet, "Only warnings and errors on standard error");
  app.add_flag("--verbose", flags.verbose, "Debug messages too on standard error");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    add_log_flags(*sub, flags);
}

std::string describe_parse_error(const CLI::App& app, const CLI::ParseError& error) {
  // Down the parsed commands; the first word one of them could not place is the culprit.
  std::string path = "stepmap", word, word_path;
  const CLI::App* at = &app;
  const CLI::App* word_app = nullptr;
  for (;;) {
    if (!word_app) {
      const std::vector<std::string> extra = at->remaining(false);
      if (!extra.empty()) {
        word = extra.front();
        word_path = path;
        word_app = at;
      }
    }
    const std::vector<CLI::App*> parsed = at->get_subcommands();
    if (parsed.empty()) break;
    at = parsed.front();
    path += " " + at->get_name();
  }
  const auto all = [](const CLI::App*) {
    return true;
  };
  if (word_app) {
    if (word.size() > 1 && word[0] == '-' && !is_number(word))
      return word_path + ": unknown option " + in_quotes(word);
    if (!word_app->get_subcommands(all).empty() && word_app->get_subcommands().empty())
      return word_path + ": unknown command " + in_quotes(word);
    return word_path + ": unexpected argument " + in_quotes(word);
  }
  if (at->get_subcommands().empty() && at->get_require_subcommand_min() > 0) {
    std::string names;
    for (const CLI::App* sub : at->get_subcommands(all))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    return path + ": give a command (" + names + ")";
  }
  return path + ": " + error.what();
}

}  // namespace stepmap::apps
