// Keymaps: reads the paper's INI keymap files and checks a set of them,
// collecting every problem as `file:line: message` rather than stopping at the
// first. See keymap.hpp and keymaps/README.md for the rules.
#include "afeis/interpreter/keymap.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "afeis/common/text_file.hpp"

namespace afeis::interpreter {
namespace {

constexpr std::array<const char*, kSystemSymbolCount> kSystemNames = {
    "BEGIN", "END", "CALL", "CMD_SEP", "PARAM_SEP", "DO",  "DEF",   "SET",
    "NEG",   "DOT", "ADD",  "SUB",     "MUL",       "DIV", "ABORT", "UNDO",
    "CONFIRM",
};

constexpr std::array<SystemSymbol, 5> kRequired = {
    SystemSymbol::kBegin, SystemSymbol::kEnd, SystemSymbol::kCall, SystemSymbol::kCmdSep,
    SystemSymbol::kParamSep,
};

enum class Section { kNone, kUnknown, kSystem, kFn, kParam };

// One place a gesture name is written, for the vocabulary check.
struct Occurrence {
  std::string gesture;
  const char* section;  // "[system]", "[fn]" or "[param]"
  int line;
};

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool ends_with_ini(std::string_view name) {
  return name.size() >= 4 && to_lower(name.substr(name.size() - 4)) == ".ini";
}

bool is_name_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// [A-Za-z_][A-Za-z0-9_]*
bool is_name(std::string_view s) {
  if (s.empty() || !is_name_start(s.front())) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return is_name_start(c) || is_digit(c); });
}

// A gesture name: non-empty, no white space, '=', '[' or ']'.
bool is_gesture_name(std::string_view s) {
  if (s.empty()) return false;
  return std::none_of(s.begin(), s.end(),
                      [](char c) { return is_space(c) || c == '=' || c == '[' || c == ']'; });
}

// What a file holds, quoted for a message: escaped and cut (text_file.hpp).
std::string in_quotes(std::string_view s) { return quote_input(s); }

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The directory part of `path`, for set-wide messages; "." when there is none.
std::string dir_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// DO, DEF and SET may be BEGIN's gesture or each other's (BEGIN already
// serves in their positions); NEG may be SUB's gesture (both are a minus).
bool sharing_allowed(SystemSymbol a, SystemSymbol b) {
  auto begin_like = [](SystemSymbol s) {
    return s == SystemSymbol::kBegin || s == SystemSymbol::kDo || s == SystemSymbol::kDef ||
           s == SystemSymbol::kSet;
  };
  if (begin_like(a) && begin_like(b)) return true;
  auto minus = [](SystemSymbol s) { return s == SystemSymbol::kNeg || s == SystemSymbol::kSub; };
  return minus(a) && minus(b);
}

void sort_by_line(std::vector<Diagnostic>* d, std::size_t from) {
  std::stable_sort(d->begin() + static_cast<std::ptrdiff_t>(from), d->end(),
                   [](const Diagnostic& a, const Diagnostic& b) { return a.line < b.line; });
}

// parse_keymap, also returning where each gesture name was written.
Keymap parse(std::string_view bytes, const std::string& path, int slot,
             std::vector<Diagnostic>* problems, std::vector<Occurrence>* occurrences) {
  const std::size_t first_problem = problems->size();
  auto report = [&](int line, std::string message) {
    problems->push_back(Diagnostic{path, line, std::move(message)});
  };

  Keymap km;
  km.slot = slot;
  km.path = path;

  // As read_text_file gives it, for a text that comes from memory (a test, a
  // fuzzer); once more on a file's text changes nothing but a second BOM.
  const std::string normalized = normalize_text(std::string(bytes));
  const std::string_view text = normalized;

  std::array<int, kSystemSymbolCount> system_line{};  // 0: key not given
  std::map<std::string, int> fn_line;                 // gesture → line of its [fn] entry
  std::map<std::string, int> param_line;
  std::vector<std::pair<std::string, int>> fn_or_param_values;  // gesture with a meaning, line
  std::vector<const char*> fn_or_param_section;

  Section section = Section::kNone;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view raw = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;

    const std::size_t comment = raw.find_first_of(";#");
    if (comment != std::string_view::npos) raw = raw.substr(0, comment);
    const std::string_view line = trim(raw);
    if (line.empty()) continue;

    if (line.front() == '[') {
      if (line.back() != ']') {
        report(line_no, "expected [section] or key=value, got " + in_quotes(line));
        continue;
      }
      const std::string name = to_lower(trim(line.substr(1, line.size() - 2)));
      if (name == "system") {
        section = Section::kSystem;
      } else if (name == "fn") {
        section = Section::kFn;
      } else if (name == "param") {
        section = Section::kParam;
      } else {
        section = Section::kUnknown;
        report(line_no,
               "unknown section " + escape_input(line) + " (expected [system], [fn] or [param])");
      }
      continue;
    }

    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) {
      report(line_no, "expected [section] or key=value, got " + in_quotes(line));
      continue;
    }
    const std::string_view key = trim(line.substr(0, eq));
    const std::string_view value = trim(line.substr(eq + 1));
    if (key.empty()) {
      report(line_no, "missing key before '=' in " + in_quotes(line));
      continue;
    }
    if (section == Section::kNone) {
      report(line_no, in_quotes(line) + " comes before any [section]");
      continue;
    }
    if (section == Section::kUnknown) continue;  // the section was reported

    if (section == Section::kSystem) {
      const auto sym = system_symbol_from_string(key);
      if (!sym) {
        report(line_no, "unknown [system] key " + in_quotes(key) +
                            " (expected BEGIN END CALL CMD_SEP PARAM_SEP DO DEF SET NEG DOT "
                            "ADD SUB MUL DIV ABORT UNDO)");
        continue;
      }
      const int i = static_cast<int>(*sym);
      if (system_line[i] != 0) {
        report(line_no, "[system] key " + std::string(to_string(*sym)) +
                            " given twice (first at line " + std::to_string(system_line[i]) +
                            ")");
        continue;
      }
      system_line[i] = line_no;
      if (value.empty()) continue;  // unbound (DO/DEF/SET: BEGIN serves)
      if (!is_gesture_name(value)) {
        report(line_no, "gesture name " + in_quotes(value) +
                            " must not contain white space, '=', '[' or ']'");
        continue;
      }
      km.system[i] = std::string(value);
      km.gestures[std::string(value)].system |= 1u << i;
      if (occurrences) occurrences->push_back({std::string(value), "[system]", line_no});
      continue;
    }

    // [fn] or [param]: gesture=meaning.
    const bool fn = section == Section::kFn;
    const char* section_name = fn ? "[fn]" : "[param]";
    if (!is_gesture_name(key)) {
      report(line_no,
             "gesture name " + in_quotes(key) + " must not contain white space, '=', '[' or ']'");
      continue;
    }
    const std::string gesture(key);
    auto& seen = fn ? fn_line : param_line;
    const auto earlier = seen.find(gesture);
    if (earlier != seen.end()) {
      report(line_no, "gesture " + in_quotes(gesture) + " is defined twice in " + section_name +
                          " (first at line " + std::to_string(earlier->second) + ")");
      continue;
    }
    seen.emplace(gesture, line_no);
    if (occurrences) occurrences->push_back({gesture, section_name, line_no});
    GestureMeaning& meaning = km.gestures[gesture];  // known, perhaps with no meaning
    if (value.empty()) continue;

    if (fn) {
      if (!is_name(value)) {
        report(line_no, "a [fn] value is a command name ([A-Za-z_][A-Za-z0-9_]*), not " +
                            in_quotes(value));
        continue;
      }
      meaning.fn = std::string(value);
    } else {
      ParamMeaning p;
      if (value.size() == 1 && is_digit(value.front())) {
        p.is_digit = true;
        p.digit = value.front() - '0';
      } else if (is_name(value)) {
        p.name = std::string(value);
      } else {
        report(line_no, "a [param] value is one digit 0-9 or a name, not " + in_quotes(value));
        continue;
      }
      meaning.param = std::move(p);
    }
    fn_or_param_values.emplace_back(gesture, line_no);
    fn_or_param_section.push_back(section_name);
  }

  // Required symbols.
  for (SystemSymbol s : kRequired) {
    const int i = static_cast<int>(s);
    if (system_line[i] == 0) {
      report(0, "required [system] key " + std::string(to_string(s)) + " is missing");
    } else if (km.system[i].empty()) {
      report(system_line[i], "required [system] key " + std::string(to_string(s)) + " is empty");
    }
  }

  // One gesture, two system symbols: reported at the later line.
  std::vector<int> bound;  // symbol indices with a gesture, in line order
  for (int i = 0; i < kSystemSymbolCount; ++i) {
    if (!km.system[i].empty()) bound.push_back(i);
  }
  std::sort(bound.begin(), bound.end(),
            [&](int a, int b) { return system_line[a] < system_line[b]; });
  for (std::size_t j = 0; j < bound.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const int a = bound[i];
      const int b = bound[j];
      if (km.system[a] != km.system[b]) continue;
      const auto sa = static_cast<SystemSymbol>(a);
      const auto sb = static_cast<SystemSymbol>(b);
      if (sharing_allowed(sa, sb)) continue;
      report(system_line[b], "gesture " + in_quotes(km.system[b]) + " is bound to both " +
                                 to_string(sa) + " (line " + std::to_string(system_line[a]) +
                                 ") and " + to_string(sb));
      break;  // one message per later binding
    }
  }

  // A gesture with a [system] meaning must not have a [fn] or [param] one.
  for (std::size_t k = 0; k < fn_or_param_values.size(); ++k) {
    const auto& [gesture, line] = fn_or_param_values[k];
    const GestureMeaning& m = km.gestures[gesture];
    if (m.system == 0) continue;
    int first = -1;  // the symbol bound first in the file
    for (int i = 0; i < kSystemSymbolCount; ++i) {
      if (m.has(static_cast<SystemSymbol>(i)) &&
          (first < 0 || system_line[i] < system_line[first])) {
        first = i;
      }
    }
    report(line, "gesture " + in_quotes(gesture) + " is " +
                     to_string(static_cast<SystemSymbol>(first)) +
                     " in [system]; it cannot also have a " + fn_or_param_section[k] +
                     " meaning");
  }

  sort_by_line(problems, first_problem);
  return km;
}

}  // namespace

const char* to_string(SystemSymbol s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kSystemNames.size() ? kSystemNames[i] : "?";
}

std::optional<SystemSymbol> system_symbol_from_string(std::string_view key) {
  std::string upper(key);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (int i = 0; i < kSystemSymbolCount; ++i) {
    if (upper == kSystemNames[i]) return static_cast<SystemSymbol>(i);
  }
  return std::nullopt;
}

std::string describe(const GestureMeaning& meaning) {
  std::string out;
  auto add = [&out](const std::string& part) { out += (out.empty() ? "" : " / ") + part; };
  for (int i = 0; i < kSystemSymbolCount; ++i) {
    if (meaning.has(static_cast<SystemSymbol>(i))) add(kSystemNames[static_cast<std::size_t>(i)]);
  }
  if (meaning.fn) add(*meaning.fn);
  if (meaning.param) {
    add(meaning.param->is_digit ? "digit " + std::to_string(meaning.param->digit)
                                : meaning.param->name);
  }
  return out;
}

const GestureMeaning* Keymap::find(const std::string& gesture) const {
  const auto it = gestures.find(gesture);
  return it == gestures.end() ? nullptr : &it->second;
}

std::string Diagnostic::str() const {
  if (file.empty()) return message;
  if (line == 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ": " + message;
}

const Keymap* KeymapSet::slot(int n) const {
  const auto it = slots.find(n);
  return it == slots.end() ? nullptr : &it->second;
}

Keymap parse_keymap(std::string_view text, const std::string& path, int slot,
                    std::vector<Diagnostic>* problems) {
  return parse(text, path, slot, problems, nullptr);
}

std::optional<int> slot_of_file_name(std::string_view file_name) {
  if (!ends_with_ini(file_name)) return std::nullopt;
  const std::string_view stem = file_name.substr(0, file_name.size() - 4);
  std::size_t n = 0;
  long long slot = 0;
  while (n < stem.size() && is_digit(stem[n])) {
    slot = slot * 10 + (stem[n] - '0');
    if (slot > 1000000000LL) return std::nullopt;  // no sensible slot is this large
    ++n;
  }
  if (n == 0) return std::nullopt;
  if (n < stem.size() && stem[n] != '-') return std::nullopt;
  return static_cast<int>(slot);
}

namespace {

// build_keymap_set; `whole` false when some file of the set could not be
// read, so that the set-wide checks (slot 0) do not blame what is missing on
// the files that were read.
KeymapSet build(const std::vector<std::pair<std::string, std::string>>& files,
                const std::vector<std::string>* vocabulary, std::vector<Diagnostic>* problems,
                bool whole) {
  KeymapSet set;
  if (vocabulary) set.known_gestures.insert(vocabulary->begin(), vocabulary->end());
  std::map<int, std::string> slot_file;  // slot → base name of the file that has it

  for (const auto& [path, text] : files) {
    const std::size_t first_problem = problems->size();
    const std::string name = base_name(path);
    const std::optional<int> slot = slot_of_file_name(name);
    if (!slot) {
      problems->push_back(Diagnostic{
          path, 0,
          "a keymap file is named N.ini or N-anything.ini, N the slot number; not " +
              in_quotes(name)});
    }
    std::vector<Occurrence> occurrences;
    Keymap km = parse(text, path, slot.value_or(-1), problems, &occurrences);
    for (const Occurrence& o : occurrences) {
      if (vocabulary) {
        if (!set.knows(o.gesture)) {
          problems->push_back(Diagnostic{
              path, o.line, "unknown gesture " + in_quotes(o.gesture) + " in " + o.section});
        }
      } else {
        set.known_gestures.insert(o.gesture);
      }
    }
    sort_by_line(problems, first_problem);
    if (!slot) continue;
    const auto [it, inserted] = slot_file.emplace(*slot, name);
    if (!inserted) {
      problems->push_back(Diagnostic{path, 0,
                                     "slot " + std::to_string(*slot) + " is used by both " +
                                         it->second + " and " + name});
      continue;
    }
    set.slots.emplace(*slot, std::move(km));
  }

  if (!whole) return set;
  if (files.empty()) {
    problems->push_back(Diagnostic{"", 0, "no keymap file (*.ini) given"});
  } else if (slot_file.count(0) == 0) {
    problems->push_back(Diagnostic{dir_name(files.front().first), 0,
                                   "slot 0, the keymap active at start, is missing"});
  }
  return set;
}

}  // namespace

KeymapSet build_keymap_set(const std::vector<std::pair<std::string, std::string>>& files,
                           const std::vector<std::string>* vocabulary,
                           std::vector<Diagnostic>* problems) {
  return build(files, vocabulary, problems, true);
}

KeymapSet read_keymap_set(const std::string& dir, const std::vector<std::string>* vocabulary,
                          std::vector<Diagnostic>* problems) {
  namespace fs = std::filesystem;
  auto unreadable_dir = [&](const std::string& reason) {
    problems->push_back(Diagnostic{dir, 0, "cannot read the keymap directory: " + reason, true});
    return KeymapSet{};
  };
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0) return unreadable_dir(std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) return unreadable_dir(std::strerror(ENOTDIR));
  // Every *.ini entry, whatever it is: one that is not a readable regular
  // file is named below rather than silently left out.
  std::vector<std::string> names;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  const fs::directory_iterator end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (ends_with_ini(name)) names.push_back(name);
  }
  if (ec) return unreadable_dir(ec.message());
  std::sort(names.begin(), names.end());
  if (names.empty()) {
    problems->push_back(Diagnostic{dir, 0, "no keymap file (*.ini) in this directory"});
    return KeymapSet{};
  }

  const std::string prefix = !dir.empty() && dir.back() == '/' ? dir : dir + "/";
  std::vector<std::pair<std::string, std::string>> files;
  bool unreadable = false;
  for (const std::string& name : names) {
    const std::string path = prefix + name;
    auto text = read_text_file_or_reason(path);
    if (!text.ok()) {
      problems->push_back(Diagnostic{path, 0, "cannot read the keymap file: " + text.error().message, true});
      unreadable = true;
      continue;
    }
    files.emplace_back(path, std::move(text.value()));
  }
  // The files that were read are checked all the same (every problem at
  // once); what the set as a whole lacks may be in a file that was not.
  return build(files, vocabulary, problems, !unreadable);
}

Result<KeymapSet> load_keymap_set(const std::string& dir,
                                  const std::vector<std::string>* vocabulary) {
  std::vector<Diagnostic> problems;
  KeymapSet set = read_keymap_set(dir, vocabulary, &problems);
  if (problems.empty()) return set;
  std::string message;
  for (const Diagnostic& d : problems) {
    if (!message.empty()) message += '\n';
    message += d.str();
  }
  return Error{message};
}

Result<std::vector<std::string>> read_vocabulary(const std::string& path) {
  AFEIS_TRY(text, read_text_file(path, "vocabulary file"));
  std::vector<std::string> names;
  std::map<std::string, int> line_of;
  std::string errors;
  auto fail = [&](int line, const std::string& message) {
    if (!errors.empty()) errors += '\n';
    errors += path + ":" + std::to_string(line) + ": " + message;
  };
  const std::string_view all = *text;
  int line_no = 0;
  for (std::size_t pos = 0; pos < all.size();) {
    const std::size_t nl = std::min(all.find('\n', pos), all.size());
    std::string_view line = trim(all.substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const std::string name(line);
    if (std::any_of(name.begin(), name.end(), is_space)) {
      fail(line_no, "gesture name " + in_quotes(name) + " contains white space");
      continue;
    }
    const auto [it, inserted] = line_of.emplace(name, line_no);
    if (!inserted) {
      fail(line_no, "gesture " + in_quotes(name) + " is listed twice (first at line " +
                        std::to_string(it->second) + ")");
      continue;
    }
    names.push_back(name);
  }
  if (!errors.empty()) return Error{errors};
  return names;
}

}  // namespace afeis::interpreter
