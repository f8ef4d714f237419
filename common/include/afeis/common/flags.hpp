// Command-line flags for the afeis subcommands: `--name value`,
// `--name=value`, switches, positionals, and a generated --help. An unknown
// flag or a missing value is reported naming the subcommand and the flag.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"

namespace afeis {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;  // the job ran and found a problem
inline constexpr int kExitUsage = 2;   // bad flags or unusable input

class Flags {
 public:
  // `command` as typed ("afeis dryrun"), `usage` after it ("--keymaps DIR
  // [--signals S]"), `about` a paragraph for --help.
  Flags(std::string command, std::string usage, std::string about);

  // A flag with a value; `fallback` is shown in --help and returned by get().
  Flags& value(const std::string& name, const std::string& value_name, const std::string& help,
               std::optional<std::string> fallback = std::nullopt);
  // A flag without a value.
  Flags& toggle(const std::string& name, const std::string& help);
  // Names the positional arguments for --help; `count` of them are required.
  Flags& positionals(const std::string& names, std::size_t count);

  enum class Outcome { kRun, kHelp, kError };
  // Parses args (without the program and subcommand names). Prints --help to
  // stdout, or an error and a hint to stderr.
  Outcome parse(const std::vector<std::string>& args);

  bool has(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  const std::vector<std::string>& args() const { return positional_; }

  // The flag's value as a number within [lo, hi]; the error names the flag.
  Result<std::int64_t> get_int(const std::string& name, std::int64_t lo, std::int64_t hi) const;
  Result<double> get_double(const std::string& name, double lo, double hi) const;

  // Prints "afeis dryrun: MESSAGE" to stderr; returns kExitUsage.
  int usage_error(const std::string& message) const;
  void print_help() const;

 private:
  struct Spec {
    std::string value_name;  // empty for a toggle
    std::string help;
    std::optional<std::string> fallback;
  };
  std::string command_, usage_, about_, positional_names_;
  std::size_t required_positionals_ = 0;
  std::vector<std::string> order_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::string> given_;
  std::vector<std::string> positional_;
};

// One tool of a command with tools ("afeis synth dataset").
struct Tool {
  const char* name;
  const char* summary;  // one line for the command's --help
  int (*run)(const std::vector<std::string>& args);
};

// Runs the tool that args[0] names with the rest of args. `command` as typed
// ("afeis synth"), `about` a line for --help. --help lists the tools; a
// missing or unknown tool is a usage error (exit 2).
int run_tool(const std::string& command, const std::string& about, const std::vector<Tool>& tools,
             const std::vector<std::string>& args);

}  // namespace afeis
