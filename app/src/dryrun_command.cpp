// afeis dryrun: rehearse a program before the dive. Gesture names (or a
// per-frame recognition stream through the confirmation filter) go through
// the interpreter; each completed statement prints as one JSON line.
#include <charconv>
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "afeis/common/flags.hpp"
#include "afeis/common/text_file.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "commands.hpp"
#include "confirmation_flags.hpp"
#include "recording_file.hpp"

namespace afeis::app {
namespace {

namespace ki = afeis::interpreter;

// The latest time a frame may have [ms]: ~31,700 years, far beyond any
// clock, and far enough from the int64 limit that no sum of it overflows.
constexpr std::int64_t kMaxFrameMs = 1000000000000000;  // 10^15

// The whole of `word` as a number of type T, or nullopt (from_chars: no
// sign '+', no space, no locale; out of T's range is no number).
template <typename T>
std::optional<T> number_of(const std::string& word) {
  T v{};
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, v);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

// Reads `t_ms gesture confidence` lines ('-' for no hand; '#' comments).
// t_ms: whole ms in [0, kMaxFrameMs], never less than the frame before (two
// frames may share one ms); confidence: a number in [0, 1]. The first bad
// line fails the whole file, naming file:line and the field.
Result<std::vector<ki::Recognition>> read_frames(const std::string& path) {
  AFEIS_TRY(text, read_text_file(path, "frame file"));
  std::istringstream in(*text);
  std::vector<ki::Recognition> frames;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string t, gesture, confidence, extra;
    if (!(words >> t)) continue;  // blank or comment
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (!(words >> gesture >> confidence) || (words >> extra)) {
      return Error{where + "expected 't_ms gesture confidence', got " + quote_input(line)};
    }
    ki::Recognition r;
    const auto t_ms = number_of<std::int64_t>(t);
    if (!t_ms || *t_ms < 0 || *t_ms > kMaxFrameMs) {
      return Error{where + "bad t_ms " + quote_input(t) + " (whole ms from 0 to " +
                   std::to_string(kMaxFrameMs) + ")"};
    }
    r.t_ms = *t_ms;
    if (!frames.empty() && r.t_ms < frames.back().t_ms) {
      return Error{where + "t_ms " + t + " goes back (previous frame " +
                   std::to_string(frames.back().t_ms) + ")"};
    }
    const auto c = number_of<double>(confidence);
    if (!c || !std::isfinite(*c) || *c < 0.0 || *c > 1.0) {
      return Error{where + "bad confidence " + quote_input(confidence) + " (a number from 0 to 1)"};
    }
    r.confidence = *c;
    if (gesture != "-") r.gesture = gesture;
    frames.push_back(std::move(r));
  }
  return frames;
}

}  // namespace

int run_dryrun(const std::vector<std::string>& args) {
  Flags flags("afeis dryrun", "--keymaps DIR [--signals \"A 1 D ...\" | --frames FILE | --mcap FILE] [FLAGS]",
              "Rehearses a program before the dive. Reads whitespace-separated gesture names\n"
              "from --signals or standard input ('#' and '//' start comments), or with --frames\n"
              "a per-frame stream 't_ms gesture confidence' ('-' for no hand; t_ms whole ms\n"
              "from 0 to 10^15, never going back; confidence from 0 to 1) that goes through\n"
              "the confirmation filter first; with --mcap the gesture/frames of a recorded dive\n"
              "(afeis record), their classes named by its gesture/vocabulary. Prints one JSON\n"
              "object per line for each completed statement (program, define, set, keymap),\n"
              "abort and error; with --frames or --mcap also\n"
              "each accepted signal. Exit 0 when the input ends between statements, 1 when it\n"
              "ends mid-statement or an error was printed, 2 for bad flags or files.");
  flags.value("keymaps", "DIR", "the keymap set (required)")
      .value("signals", "TEXT", "gesture names (default: read standard input)")
      .value("frames", "FILE", "a per-frame recognition stream instead of gesture names")
      .value("mcap", "FILE", "the gesture/frames of a recorded dive (an MCAP file of afeis record)")
      .value("source", "ID", "with --mcap: the camera (default: the first with a vocabulary)")
      .value("vocabulary", "FILE", "gesture names the recognizer knows, one per line")
      .value("max-commands", "N", "commands in one expanded program", "10000")
      .value("max-steps", "N", "commands and variable operations one program may run", "1000000")
      .value("max-signals", "N", "signals in one statement", "1000")
      .value("max-depth", "N", "loops and function calls nested inside each other", "100")
      .value("timeout", "S", "drop a half-finished statement after S s without a signal; 0: never",
             "30")
      .value("confirm", "MODE", "confirmation filter for --frames: edge or window", "edge");
  add_confirmation_flags(flags);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  if (!flags.has("keymaps")) return flags.usage_error("missing --keymaps DIR");
  if (flags.has("signals") + flags.has("frames") + flags.has("mcap") > 1) {
    return flags.usage_error("give one of --signals, --frames and --mcap");
  }
  if (flags.has("source") && !flags.has("mcap")) return flags.usage_error("--source: only with --mcap");

  ki::InterpreterOptions options;
  struct Limit {
    const char* flag;
    std::int64_t* field;
    std::int64_t hi;
  };
  for (const Limit& l : {Limit{"max-commands", &options.limits.max_commands, 100000000},
                         Limit{"max-steps", &options.limits.max_steps, 1000000000},
                         Limit{"max-signals", &options.limits.max_statement_signals, 1000000},
                         Limit{"max-depth", &options.limits.max_depth, 1000}}) {
    auto v = flags.get_int(l.flag, 1, l.hi);
    if (!v.ok()) return flags.usage_error(v.error().message);
    *l.field = *v;
  }
  auto timeout = flags.get_double("timeout", 0.0, 86400.0);
  if (!timeout.ok()) return flags.usage_error(timeout.error().message);
  options.timeout_ms = static_cast<std::int64_t>(*timeout * 1000.0);

  std::vector<std::string> vocabulary;
  if (flags.has("vocabulary")) {
    auto v = ki::read_vocabulary(*flags.get("vocabulary"));
    if (!v.ok()) return flags.usage_error(v.error().message);
    vocabulary = std::move(v.value());
  }
  auto keymaps = ki::load_keymap_set(*flags.get("keymaps"),
                                     flags.has("vocabulary") ? &vocabulary : nullptr);
  if (!keymaps.ok()) {
    std::cerr << keymaps.error().message << "\n";
    return flags.usage_error("the keymap set " + *flags.get("keymaps") + " has problems");
  }
  ki::Interpreter interpreter(std::move(keymaps.value()), options);

  bool failed = false;
  auto print = [&failed](const std::vector<ki::Event>& events) {
    for (const ki::Event& e : events) {
      std::cout << ki::to_json(e) << "\n";
      if (e.kind == ki::Event::Kind::kError) failed = true;
    }
  };

  if (flags.has("frames") || flags.has("mcap")) {
    auto config = confirmation_config(flags, "confirm");
    if (!config.ok()) return flags.usage_error(config.error().message);
    Result<std::vector<ki::Recognition>> frames = std::vector<ki::Recognition>{};
    if (flags.has("frames")) {
      frames = read_frames(*flags.get("frames"));
    } else {
      const std::string path = *flags.get("mcap");
      auto recorded = services::read_recorded_frames(path, flags.has("source") ? *flags.get("source") : "");
      if (!recorded.ok()) return flags.usage_error(recorded.error().message);
      if (!recorded->problem.empty()) std::cerr << "afeis dryrun: " << path << ": " << recorded->problem << "\n";
      if (recorded->skipped > 0) {
        std::cerr << "afeis dryrun: " << path << ": " << recorded->skipped << " frames of " << recorded->source
                  << " before its gesture/vocabulary are left out (as the interpreter does)\n";
      }
      frames = std::move(recorded->frames);
    }
    if (!frames.ok()) return flags.usage_error(frames.error().message);
    auto filter = ki::make_confirmation_filter(*config);
    if (!filter.ok()) return flags.usage_error(filter.error().message);
    std::int64_t signal_index = 0;
    auto accept = [&](const std::vector<ki::ConfirmedSignal>& signals) {
      for (const ki::ConfirmedSignal& s : signals) {
        std::cout << "{\"kind\":\"signal\",\"index\":" << signal_index++
                  << ",\"gesture\":" << ki::json_string(s.gesture) << ",\"t_ms\":" << s.t_ms
                  << ",\"support\":" << ki::json_number(s.support) << "}\n";
        print(interpreter.feed(s.gesture, s.t_ms).events);
      }
    };
    for (const ki::Recognition& frame : *frames) {
      print(interpreter.tick(frame.t_ms));
      accept((*filter)->push(frame));
    }
    if (!frames->empty()) {
      // The stream has ended: close the last window mode interval.
      accept((*filter)->flush(frames->back().t_ms + config->window_ms));
    }
  } else {
    std::string text;
    if (flags.has("signals")) {
      text = *flags.get("signals");
    } else {
      // Read as every text file is; a pipe or a terminal is fine here.
      auto in = read_text_input(0, "standard input", "program");
      if (!in.ok()) return flags.usage_error(in.error().message);
      text = std::move(in.value());
    }
    for (const std::string& gesture : ki::split_signals(text)) {
      print(interpreter.feed(gesture).events);
    }
  }

  if (interpreter.in_statement()) {
    std::string pending;
    for (const ki::Signal& s : interpreter.pending()) pending += " " + escape_input(s.gesture);
    std::string next;
    for (const std::string& g : interpreter.expected_gestures()) next += " " + escape_input(g);
    std::cerr << "afeis dryrun: the input ended in the middle of a statement:" << pending
              << "\n  next may come:" << next << "\n";
    return kExitFailed;
  }
  return failed ? kExitFailed : kExitOk;
}

}  // namespace afeis::app
