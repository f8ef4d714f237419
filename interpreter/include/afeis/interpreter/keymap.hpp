// Keymaps: what each gesture means, read from the paper's INI files. A keymap
// set is a directory of files `N.ini` or `N-anything.ini`; N is the slot that
// `SET N` loads, slot 0 is active at start. See keymaps/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "afeis/common/result.hpp"

namespace afeis::interpreter {

// The grammar's terminal symbols that a [system] key binds to a gesture.
// BEGIN END CALL CMD_SEP PARAM_SEP are required; the rest are optional.
enum class SystemSymbol : std::uint8_t {
  kBegin,
  kEnd,
  kCall,
  kCmdSep,
  kParamSep,
  kDo,     // empty: BEGIN serves (the paper's `<do> ::= DO | BEGIN`)
  kDef,    // empty: BEGIN serves
  kSet,    // empty: BEGIN serves
  kNeg,    // negative sign of a <num>
  kDot,    // decimal point of a <num>
  kAdd,    // math-fn operators
  kSub,
  kMul,
  kDiv,
  kAbort,  // ours: discard the statement in progress, stop the vehicle
  kUndo,   // ours: remove the last accepted signal of the statement
  kConfirm,  // ours: run the statement read back (InterpreterOptions::read_back)
};
inline constexpr int kSystemSymbolCount = 17;

// "BEGIN", "CMD_SEP", ... as written in a keymap file.
const char* to_string(SystemSymbol s);
// The symbol for a [system] key, case-insensitive; nullopt if unknown.
std::optional<SystemSymbol> system_symbol_from_string(std::string_view key);

// A [param] meaning: a digit 0-9 (part of a <num>) or a named value (PARAM).
struct ParamMeaning {
  bool is_digit = false;
  int digit = 0;      // when is_digit
  std::string name;   // when !is_digit, e.g. "LOC1"
};

// Everything one gesture means in one keymap file. A gesture that the file
// names with empty values is known but means nothing (the paper's "empty
// definition"): the interpreter ignores it.
struct GestureMeaning {
  std::uint32_t system = 0;           // bit set of SystemSymbol
  std::optional<std::string> fn;      // [fn] meaning: a command name
  std::optional<ParamMeaning> param;  // [param] meaning

  bool has(SystemSymbol s) const { return (system >> static_cast<int>(s)) & 1u; }
  bool empty() const { return system == 0 && !fn && !param; }
};

// What a gesture means, as a person reads it (afeis/keymaps, the console):
// its system symbols in the order of SystemSymbol ("BEGIN", "CMD_SEP"), its
// [fn] command name, its [param] digit ("digit 3") or named value ("LOC1"),
// joined by " / "; "" for a gesture named with empty values.
std::string describe(const GestureMeaning& meaning);

// One keymap file.
struct Keymap {
  int slot = 0;
  std::string path;  // as given, for messages
  // Every gesture the file names, with its meanings.
  std::map<std::string, GestureMeaning> gestures;
  // The gesture bound to each system symbol; empty string when unbound.
  std::array<std::string, kSystemSymbolCount> system;

  // The meanings of `gesture`, or nullptr if this file does not name it.
  const GestureMeaning* find(const std::string& gesture) const;
  // The gesture bound to `s`, or "" when unbound.
  const std::string& gesture_for(SystemSymbol s) const {
    return system[static_cast<int>(s)];
  }
};

// One problem found in a keymap set: `file:line: message` (line 0: the file
// or the set as a whole, printed as `file: message`).
struct Diagnostic {
  std::string file;
  int line = 0;
  std::string message;
  // The file or directory could not be read at all (nothing of it was
  // checked): `afeis keymap check` exits 2 for it, as for a bad argument.
  bool unreadable = false;
  std::string str() const;
};

// All keymap files of a set, by slot, and the gestures that exist.
struct KeymapSet {
  std::map<int, Keymap> slots;
  // The vocabulary when one was given; otherwise every gesture that any file
  // of the set names (with or without a meaning).
  std::set<std::string> known_gestures;

  // The keymap in slot `n`, or nullptr.
  const Keymap* slot(int n) const;
  bool knows(const std::string& gesture) const { return known_gestures.count(gesture) > 0; }
};

// Parses the text of one keymap file. Every problem is appended to
// `problems` (never null) as `path:line: message`; what could be read is
// returned all the same.
Keymap parse_keymap(std::string_view text, const std::string& path, int slot,
                    std::vector<Diagnostic>* problems);

// The slot of a keymap file name (`3.ini`, `3-lights.ini` → 3); nullopt if
// the name does not have that form.
std::optional<int> slot_of_file_name(std::string_view file_name);

// Builds a set from in-memory files {file path, text}. Checks each file, a
// slot used twice, a missing slot 0, and, when `vocabulary` is given, every
// gesture name against it. Problems go to `problems` (never null).
KeymapSet build_keymap_set(const std::vector<std::pair<std::string, std::string>>& files,
                           const std::vector<std::string>* vocabulary,
                           std::vector<Diagnostic>* problems);

// Reads every `*.ini` of directory `dir` (other files are left alone) and
// builds the set as above. An unreadable directory is a problem too.
KeymapSet read_keymap_set(const std::string& dir, const std::vector<std::string>* vocabulary,
                          std::vector<Diagnostic>* problems);

// read_keymap_set, failing unless there was no problem at all; the error
// lists every problem, one per line.
Result<KeymapSet> load_keymap_set(const std::string& dir,
                                  const std::vector<std::string>* vocabulary = nullptr);

// Reads a vocabulary file: one gesture name per line; blank lines and lines
// starting with '#' are skipped. Fails naming the file if it cannot be read,
// or `file:line` for a name given twice or containing white space.
Result<std::vector<std::string>> read_vocabulary(const std::string& path);

}  // namespace afeis::interpreter
