// afeis keymap check DIR [--vocabulary FILE]: every problem of a keymap set.
#include <iostream>

#include "afeis/interpreter/keymap.hpp"
#include "commands.hpp"
#include "afeis/common/flags.hpp"

namespace afeis::app {

namespace ki = afeis::interpreter;

static int run_keymap_check(const std::vector<std::string>& args) {
  Flags flags("afeis keymap check", "DIR [--vocabulary FILE]",
              "Validates the keymap set in DIR (files N.ini or N-name.ini; N is the slot that\n"
              "SET N loads) and prints every problem as file:line: message. Exit 0 when the\n"
              "set is sound, 1 when it has problems, 2 for bad flags or when DIR, a file in it\n"
              "or the vocabulary cannot be read.");
  flags.value("vocabulary", "FILE", "gesture names the recognizer knows, one per line")
      .positionals("DIR", 1);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  std::vector<std::string> vocabulary;
  if (flags.has("vocabulary")) {
    auto v = ki::read_vocabulary(*flags.get("vocabulary"));
    if (!v.ok()) return flags.usage_error(v.error().message);
    vocabulary = std::move(v.value());
  }
  const std::string& dir = flags.args()[0];
  std::vector<ki::Diagnostic> problems;
  ki::KeymapSet set =
      ki::read_keymap_set(dir, flags.has("vocabulary") ? &vocabulary : nullptr, &problems);
  bool unreadable = false;
  for (const ki::Diagnostic& d : problems) {
    std::cout << d.str() << "\n";
    unreadable = unreadable || d.unreadable;
  }
  if (!problems.empty()) {
    std::cout << dir << ": " << problems.size() << (problems.size() == 1 ? " problem" : " problems")
              << "\n";
    // A file that could not be read is a bad input, like a bad flag: the set
    // was not checked whole.
    return unreadable ? kExitUsage : kExitFailed;
  }
  std::cout << dir << ": ok, " << set.slots.size() << (set.slots.size() == 1 ? " keymap" : " keymaps")
            << " (slots";
  for (const auto& [slot, km] : set.slots) std::cout << " " << slot;
  std::cout << ")\n";
  return kExitOk;
}

int run_keymap(const std::vector<std::string>& args) {
  return run_tool("afeis keymap", "Keymap tools.",
                  {{"check", "validate a keymap set: DIR [--vocabulary FILE]", run_keymap_check}}, args);
}

}  // namespace afeis::app
