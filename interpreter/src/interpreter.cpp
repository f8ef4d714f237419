// The streaming interpreter: signals in, statements out, definitions kept.
#include "afeis/interpreter/interpreter.hpp"

#include "afeis/common/text_file.hpp"

#include <charconv>
#include <cstdio>
#include <optional>
#include <set>
#include <utility>

namespace afeis::interpreter {

Interpreter::Interpreter(KeymapSet keymaps, InterpreterOptions options)
    : keymaps_(std::move(keymaps)),
      options_(options),
      parser_(0, ParseContext{&keymaps_, &functions_, options_.limits, &facts_}) {
  update_expected();  // what may start a statement
}

ParseContext Interpreter::context() {
  return ParseContext{&keymaps_, &functions_, options_.limits, &facts_};
}

void Interpreter::update_expected() {
  NeedMore more = parser_.need();
  keymap_ = more.keymap;
  expected_ = std::move(more.expected);
}

void Interpreter::drop_statement() {
  parser_ = StatementParser(statement_keymap_, context());
  held_.reset();
  update_expected();
}

// A complete parser cannot pop its last signal (it keeps no state after the
// one that completed it), so the statement is read again without it: each
// of those signals needed more before, and reading them is O(signals).
void Interpreter::reopen() {
  const std::vector<Signal> keep(pending().begin(), pending().end() - 1);
  parser_ = StatementParser(statement_keymap_, context());
  held_.reset();
  for (const Signal& s : keep) parser_.push(s, context());
  update_expected();
}

// After a rejected statement the signals that follow are most likely the
// rest of it: each would be an error of its own, so they are skipped up to
// the next one that can start a statement, and that is said once.
static void enter_recovery(bool* recovering, bool* reported) {
  *recovering = true;
  *reported = false;
}

FeedResult Interpreter::reject(Event error) {
  drop_statement();
  last_error_ = error;
  enter_recovery(&recovering_, &skip_reported_);
  FeedResult r;
  r.disposition = Disposition::kRejected;
  r.events.push_back(std::move(error));
  return r;
}

FeedResult Interpreter::skip(std::int64_t index, const std::string& gesture) {
  FeedResult r;
  r.disposition = Disposition::kIgnored;
  if (skip_reported_) return r;
  skip_reported_ = true;
  Event e;
  e.kind = Event::Kind::kSkip;
  e.error = SignalError{index, gesture, "explist",
                        "skipping signals up to the next statement start (BEGIN, DEF or SET) "
                        "after the rejected statement"};
  r.events.push_back(std::move(e));
  return r;
}

static Event error_event(SignalError error) {
  Event e;
  e.kind = Event::Kind::kError;
  e.error = std::move(error);
  return e;
}

FeedResult Interpreter::feed(const std::string& gesture, std::int64_t t_ms) {
  std::vector<Event> before = tick(t_ms);
  auto with_before = [&before](FeedResult r) {
    r.events.insert(r.events.begin(), before.begin(), before.end());
    return r;
  };
  const std::int64_t index = next_index_++;

  if (!keymaps_.knows(gesture)) {
    if (recovering_) return with_before(skip(index, gesture));
    return with_before(reject(error_event(
        {index, gesture, "signal",
         "unknown gesture " + quote_input(gesture) + ": no keymap or vocabulary has it"})));
  }
  const Keymap* km = keymaps_.slot(keymap_);
  const GestureMeaning* m = km == nullptr ? nullptr : km->find(gesture);
  FeedResult r;
  if (m == nullptr || m->empty()) {  // the paper's empty definition: noise
    r.disposition = Disposition::kIgnored;
    return with_before(r);
  }
  last_signal_ms_ = t_ms;
  if (m->has(SystemSymbol::kAbort)) {
    drop_statement();
    recovering_ = false;  // the diver starts afresh
    r.disposition = Disposition::kAborted;
    Event e;
    e.kind = Event::Kind::kAbort;
    r.events.push_back(e);
    return with_before(r);
  }
  if (m->has(SystemSymbol::kUndo)) {
    if (held_) {
      reopen();
    } else if (in_statement()) {
      parser_.pop();
      update_expected();
    }
    r.disposition = Disposition::kUndone;
    return with_before(r);
  }
  if (held_) {
    // Read-back: only CONFIRM (or UNDO, ABORT above) acts on a statement
    // waiting to be confirmed; a stray shape must not change it.
    if (!m->has(SystemSymbol::kConfirm)) {
      r.disposition = Disposition::kIgnored;
      return with_before(r);
    }
    Complete done = std::move(*held_);
    held_.reset();
    r.events = complete(std::move(done));
    if (!r.events.empty() && r.events.back().kind == Event::Kind::kError) {
      r.disposition = Disposition::kRejected;
    }
    return with_before(r);
  }
  if (m->system == (1u << static_cast<int>(SystemSymbol::kConfirm))) {
    // CONFIRM with nothing read back: nothing to confirm.
    r.disposition = Disposition::kIgnored;
    return with_before(r);
  }
  if (recovering_ && !in_statement()) {
    if (!(matches(*m, SymbolKind::kBegin) || matches(*m, SymbolKind::kDef) ||
          matches(*m, SymbolKind::kSet))) {
      return with_before(skip(index, gesture));
    }
    recovering_ = false;
  }
  if (static_cast<std::int64_t>(pending().size()) >= options_.limits.max_statement_signals) {
    return with_before(reject(error_event(
        {index, gesture, "explist",
         "the statement is longer than " + std::to_string(options_.limits.max_statement_signals) +
             " signals (the limit)"})));
  }

  // With read-back the diver sees the statement: a signal that breaks a
  // rule is refused alone and the statement stays as it was.
  std::optional<StatementParser> saved;
  if (options_.read_back) saved = parser_;
  ParseOutcome outcome = parser_.push(Signal{gesture, index}, context());
  if (auto* error = std::get_if<SignalError>(&outcome)) {
    if (saved) {
      parser_ = std::move(*saved);
      Event e = error_event(std::move(*error));
      last_error_ = e;
      r.disposition = Disposition::kRejected;
      r.events.push_back(std::move(e));
      return with_before(r);
    }
    return with_before(reject(error_event(std::move(*error))));
  }
  if (auto* done = std::get_if<Complete>(&outcome)) {
    if (options_.read_back) {
      held_ = std::move(*done);
      expected_.clear();
      return with_before(r);
    }
    r.events = complete(std::move(*done));
    if (!r.events.empty() && r.events.back().kind == Event::Kind::kError) {
      r.disposition = Disposition::kRejected;
    }
  } else {
    update_expected();
  }
  return with_before(r);
}

std::optional<SignalError> Interpreter::check_redefinition(int slot, std::int64_t old_depth,
                                                           const Signal& at) {
  // Only a deeper body can take a function that calls it over the limit.
  if (facts_.depth(slot, functions_) <= old_depth) return std::nullopt;
  for (const auto& [caller, f] : functions_) {
    const std::int64_t d = facts_.depth(caller, functions_);
    if (d > options_.limits.max_depth) {
      return SignalError{at.index, at.gesture, "def-fn",
                         "nested too deeply at signal " + std::to_string(at.index) +
                             ": with this definition function " + std::to_string(caller) +
                             " would nest " + std::to_string(d) + " levels, more than " +
                             std::to_string(options_.limits.max_depth) +
                             " loops and function calls inside each other (the limit)"};
    }
  }
  return std::nullopt;
}

std::vector<Event> Interpreter::complete(Complete done) {
  Event e;
  Statement& st = done.statement;
  auto fail = [this](SignalError error) {
    Event err = error_event(std::move(error));
    drop_statement();
    last_error_ = err;
    enter_recovery(&recovering_, &skip_reported_);
    return std::vector<Event>{err};
  };
  switch (st.kind) {
    case Statement::Kind::kProgram: {
      auto result = evaluate(st.loop, functions_, &variables_, options_.limits);
      if (auto* error = std::get_if<SignalError>(&result)) return fail(std::move(*error));
      e.kind = Event::Kind::kProgram;
      e.program = std::move(std::get<Program>(result));
      break;
    }
    case Statement::Kind::kDefine: {
      Function f;
      f.body = std::move(st.body);
      for (const Signal& s : pending()) f.source.push_back(s.gesture);
      f.source_keymap = statement_keymap_;
      auto old = functions_.find(st.slot);
      const bool existed = old != functions_.end();
      const std::int64_t old_depth = existed ? facts_.depth(st.slot, functions_) : 0;
      Function previous;
      if (existed) previous = std::move(old->second);
      functions_[st.slot] = std::move(f);
      facts_.clear();
      if (existed) {
        if (auto error = check_redefinition(st.slot, old_depth, pending().back())) {
          functions_[st.slot] = std::move(previous);
          facts_.clear();
          return fail(std::move(*error));
        }
      }
      e.kind = Event::Kind::kDefine;
      e.slot = st.slot;
      break;
    }
    case Statement::Kind::kSetVar:
      variables_[st.slot] = st.value;
      e.kind = Event::Kind::kSet;
      e.slot = st.slot;
      e.value = st.value;
      break;
    case Statement::Kind::kChangeKeymap:
      e.kind = Event::Kind::kKeymap;
      e.slot = st.slot;
      break;
  }
  statement_keymap_ = done.keymap;
  drop_statement();
  return {e};
}

std::vector<Event> Interpreter::tick(std::int64_t t_ms) {
  if (options_.timeout_ms <= 0 || !in_statement() ||
      t_ms - last_signal_ms_ < options_.timeout_ms) {
    return {};
  }
  const Signal last = pending().back();
  Event e = error_event({last.index, last.gesture, "timeout",
                         "no signal for " + json_number(static_cast<double>(options_.timeout_ms) / 1000.0) +
                             " s: the statement in progress was dropped"});
  drop_statement();
  last_error_ = e;
  enter_recovery(&recovering_, &skip_reported_);
  return {e};
}

std::vector<std::string> Interpreter::expected_gestures() const {
  const Keymap* km = keymaps_.slot(keymap_);
  if (km == nullptr) return {};
  if (held_) {  // read back: only CONFIRM runs it (UNDO and ABORT are always there)
    const std::string& confirm = km->gesture_for(SystemSymbol::kConfirm);
    return confirm.empty() ? std::vector<std::string>{} : std::vector<std::string>{confirm};
  }
  std::set<std::string> out;
  for (SymbolKind k : expected_) {
    for (std::string& g : gestures_for(*km, k)) out.insert(std::move(g));
  }
  return {out.begin(), out.end()};
}

std::vector<std::string> split_signals(const std::string& text) {
  std::vector<std::string> out;
  std::string word;
  bool comment = false;
  auto flush = [&]() {
    if (!word.empty()) out.push_back(std::move(word));
    word.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      comment = false;
      flush();
    } else if (comment) {
      continue;
    } else if (c == '#' || (c == '/' && i + 1 < text.size() && text[i + 1] == '/')) {
      comment = true;
      flush();
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      flush();
    } else {
      word += c;
    }
  }
  flush();
  return out;
}

std::string json_number(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) return "null";
  return std::string(buf, end);
}

// Valid UTF-8 whatever the bytes of `s` (a gesture name from a file or a
// recognizer): `"` `\\` and every control character (U+0000-U+001F, U+007F)
// escaped, each maximal ill-formed UTF-8 subsequence (a stray continuation
// byte, a truncated, overlong or surrogate sequence, beyond U+10FFFF)
// replaced by U+FFFD, as Unicode recommends (docs/grammar.md).
std::string json_string(const std::string& s) {
  static const char kReplacement[] = "\xEF\xBF\xBD";  // U+FFFD
  std::string out = "\"";
  const std::size_t n = s.size();
  auto byte = [&s](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = byte(i);
    if (c < 0x80) {
      switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
          if (c < 0x20 || c == 0x7f) {
            char esc[8];
            std::snprintf(esc, sizeof esc, "\\u%04x", c);
            out += esc;
          } else {
            out += static_cast<char>(c);
          }
      }
      ++i;
      continue;
    }
    // The length of the sequence `c` starts and the range of its second byte
    // (Unicode Table 3-7); 0: `c` starts none.
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // not overlong
      if (c == 0xED) hi = 0x9F;  // not a surrogate
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;  // not overlong
      if (c == 0xF4) hi = 0x8F;  // not beyond U+10FFFF
    }
    std::size_t good = len == 0 ? 0 : 1;  // bytes of the sequence that fit
    while (good > 0 && good < len && i + good < n) {
      const unsigned char b = byte(i + good);
      const bool fits = good == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
      if (!fits) break;
      ++good;
    }
    if (len != 0 && good == len) {
      out.append(s, i, len);
      i += len;
    } else {
      out += kReplacement;  // one for the maximal subpart, or for the lone byte
      i += good == 0 ? 1 : good;
    }
  }
  return out + "\"";
}

std::string to_json(const Event& e) {
  switch (e.kind) {
    case Event::Kind::kProgram: {
      std::string out = "{\"kind\":\"program\",\"commands\":[";
      for (std::size_t i = 0; i < e.program.size(); ++i) {
        const Command& c = e.program[i];
        out += (i ? "," : "") + std::string("{\"name\":") + json_string(c.name) + ",\"args\":[";
        for (std::size_t j = 0; j < c.args.size(); ++j) {
          const Value& v = c.args[j];
          out += (j ? "," : "") + (v.is_number ? json_number(v.number) : json_string(v.name));
        }
        out += "]}";
      }
      return out + "]}";
    }
    case Event::Kind::kDefine:
      return "{\"kind\":\"define\",\"function\":" + std::to_string(e.slot) + "}";
    case Event::Kind::kSet:
      return "{\"kind\":\"set\",\"variable\":" + std::to_string(e.slot) +
             ",\"value\":" + json_number(e.value) + "}";
    case Event::Kind::kKeymap:
      return "{\"kind\":\"keymap\",\"slot\":" + std::to_string(e.slot) + "}";
    case Event::Kind::kAbort:
      return "{\"kind\":\"abort\"}";
    case Event::Kind::kError:
      return "{\"kind\":\"error\",\"index\":" + std::to_string(e.error.index) +
             ",\"signal\":" + json_string(e.error.gesture) +
             ",\"rule\":" + json_string(e.error.rule) +
             ",\"message\":" + json_string(e.error.message) + "}";
    case Event::Kind::kSkip:
      return "{\"kind\":\"skip\",\"index\":" + std::to_string(e.error.index) +
             ",\"signal\":" + json_string(e.error.gesture) +
             ",\"message\":" + json_string(e.error.message) + "}";
  }
  return "{}";
}

}  // namespace afeis::interpreter
