// Fuzzes keymap parsing: whatever the files say, build_keymap_set must not
// crash, every problem must point into a given file, every gesture named is
// known to the set, and a slot reported clean has the five required system
// symbols bound.
// Input: up to 4 file texts separated by NUL bytes, named 0.ini, 1.ini, ...
// (the last one keeps any further NULs).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "afeis/interpreter/keymap.hpp"

namespace {

using afeis::interpreter::Diagnostic;
using afeis::interpreter::KeymapSet;
using afeis::interpreter::SystemSymbol;

constexpr std::size_t kMaxFiles = 4;

constexpr SystemSymbol kRequired[] = {SystemSymbol::kBegin, SystemSymbol::kEnd,
                                      SystemSymbol::kCall, SystemSymbol::kCmdSep,
                                      SystemSymbol::kParamSep};

// Lines a diagnostic may name: one per '\n', plus a last line without one.
long line_count(const std::string& text) {
  return static_cast<long>(std::count(text.begin(), text.end(), '\n')) + 1;
}

void check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);

  std::vector<std::pair<std::string, std::string>> files;
  std::size_t start = 0;
  while (files.size() + 1 < kMaxFiles) {
    const std::size_t nul = input.find('\0', start);
    if (nul == std::string::npos) break;
    files.emplace_back(std::to_string(files.size()) + ".ini", input.substr(start, nul - start));
    start = nul + 1;
  }
  files.emplace_back(std::to_string(files.size()) + ".ini", input.substr(start));

  std::vector<Diagnostic> problems;
  const KeymapSet set = afeis::interpreter::build_keymap_set(files, nullptr, &problems);

  for (const Diagnostic& d : problems) {
    check(!d.message.empty());
    const auto file = std::find_if(files.begin(), files.end(),
                                   [&](const auto& f) { return f.first == d.file; });
    check(file != files.end());
    check(d.line >= 0 && d.line <= line_count(file->second));
  }

  for (const auto& entry : set.slots) {
    const auto& keymap = entry.second;
    check(keymap.slot == entry.first);
    const bool reported = std::any_of(problems.begin(), problems.end(),
                                      [&](const Diagnostic& d) { return d.file == keymap.path; });
    // With no vocabulary, every gesture a file names is known to the set.
    for (const auto& g : keymap.gestures) check(set.knows(g.first));
    if (reported) continue;
    for (SystemSymbol s : kRequired) check(!keymap.gesture_for(s).empty());
  }
  return 0;
}
