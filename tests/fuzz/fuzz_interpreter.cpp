// Fuzz target for the signal parser and evaluator: every input byte is one
// signal (a gesture of a keymap set with every system symbol, or a gesture
// no keymap knows), every second byte pair moves the clock. Checks that the
// interpreter never crashes, keeps its limits, names every error's place,
// always knows what may come next, and is deterministic.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"

namespace ki = afeis::interpreter;

namespace {

// Slot 0: the paper's first file plus every optional symbol of ours; slot 1:
// the paper's second file; slot 2: DEF, SET and DO on their own gestures.
const char* kSlot0 =
    "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\nNEG=N\nSUB=N\nDOT=P\n"
    "ADD=ad\nMUL=mu\nDIV=di\nABORT=ab\nUNDO=un\n"
    "[fn]\n0=FORWARD\n1=LEFT\n2=RIGHT\nF=FOLLOW\nL=\n"
    "[param]\n0=0\n1=1\n2=2\n3=3\n9=9\nF=LOC1\n";
const char* kSlot1 =
    "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n"
    "[fn]\n0=UP\n1=DOWN\n2=SNAPSHOT\n[param]\n0=0\n1=1\n2=2\n3=3\n";
const char* kSlot2 =
    "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\nDEF=X\nSET=Y\nDO=Z\n"
    "[fn]\n0=HOVER\n[param]\n0=0\n1=1\n";

const std::vector<std::string> kGestures = {
    "A", "B", "C", "D", "E", "N", "P", "ad", "mu", "di", "ab", "un", "0", "1",
    "2", "3", "9", "F", "L", "X", "Y", "Z", "unknown"};

ki::KeymapSet make_keymaps() {
  std::vector<ki::Diagnostic> problems;
  ki::KeymapSet set =
      ki::build_keymap_set({{"0.ini", kSlot0}, {"1.ini", kSlot1}, {"2.ini", kSlot2}}, nullptr,
                           &problems);
  if (!problems.empty()) __builtin_trap();  // the fixture itself is wrong
  return set;
}

std::vector<std::string> run(const std::uint8_t* data, std::size_t size, bool check) {
  static const ki::KeymapSet keymaps = make_keymaps();
  ki::InterpreterOptions options;
  options.limits.max_commands = 300;
  options.limits.max_steps = 3000;
  options.limits.max_statement_signals = 80;
  options.timeout_ms = 5000;
  ki::Interpreter in(keymaps, options);
  std::vector<std::string> log;
  std::int64_t t = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t b = data[i];
    if (b >= 0xF0) {  // a quiet spell: the clock moves on
      t += (b - 0xF0 + 1) * 1000;
      for (const ki::Event& e : in.tick(t)) log.push_back(ki::to_json(e));
      continue;
    }
    t += 100;
    const std::string& gesture = kGestures[b % kGestures.size()];
    ki::FeedResult r = in.feed(gesture, t);
    for (const ki::Event& e : r.events) {
      log.push_back(ki::to_json(e));
      if (!check) continue;
      if (e.kind == ki::Event::Kind::kProgram &&
          static_cast<std::int64_t>(e.program.size()) > options.limits.max_commands) {
        __builtin_trap();
      }
      if (e.kind == ki::Event::Kind::kError &&
          (e.error.message.empty() || e.error.rule.empty() || e.error.gesture.empty() ||
           e.error.index < 0 || e.error.index > static_cast<std::int64_t>(i))) {
        __builtin_trap();
      }
    }
    if (!check) continue;
    if (r.disposition == ki::Disposition::kRejected && in.in_statement()) __builtin_trap();
    if (keymaps.slot(in.active_keymap()) == nullptr) __builtin_trap();
    if (in.expected().empty()) __builtin_trap();  // something can always come next
    if (static_cast<std::int64_t>(in.pending().size()) > options.limits.max_statement_signals) {
      __builtin_trap();
    }
  }
  return log;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;  // statements are short; long inputs only cost time
  if (run(data, size, true) != run(data, size, false)) __builtin_trap();  // deterministic
  return 0;
}
