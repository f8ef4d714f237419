// The confirmation filter's flags (confirmation_flags.hpp).
#include "confirmation_flags.hpp"

#include <cstdint>
#include <sstream>

namespace afeis::app {

namespace ki = afeis::interpreter;

namespace {

template <typename T>
std::string text_of(T v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

void add_confirmation_flags(Flags& flags, const ki::ConfirmationConfig& d) {
  flags.value("window-ms", "MS", "window mode: interval length [ms]", text_of(d.window_ms))
      .value("threshold", "X", "window mode: accept when count > X * frames in the interval", text_of(d.threshold))
      .value("min-confidence", "X", "frames below this confidence count as no hand", text_of(d.min_confidence))
      .value("edge-window-ms", "MS", "edge mode: sliding window [ms]", text_of(d.edge_window_ms))
      .value("accept-support", "X", "edge mode: support that accepts a gesture", text_of(d.accept_support))
      .value("release-support", "X", "edge mode: support at or below which it re-arms", text_of(d.release_support))
      .value("min-frames", "N", "edge mode: frames needed in the window", text_of(d.min_frames))
      .value("repeat-gap-ms", "MS", "edge mode: the same gesture again only after a gap this long [ms]",
             text_of(d.repeat_gap_ms))
      .toggle("weighted", "edge mode: weight votes by confidence");
}

Result<ki::ConfirmationConfig> confirmation_config(const Flags& flags, const std::string& mode_flag,
                                                  const ki::ConfirmationConfig& defaults) {
  ki::ConfirmationConfig c = defaults;
  auto mode = ki::confirmation_mode_from_string(*flags.get(mode_flag));
  if (!mode) return Error{"--" + mode_flag + " must be 'edge' or 'window', got '" + *flags.get(mode_flag) + "'"};
  c.mode = *mode;
  struct Int {
    const char* flag;
    std::int64_t* field;
    std::int64_t lo, hi;
  };
  std::int64_t min_frames = c.min_frames;
  for (const Int& f : {Int{"window-ms", &c.window_ms, 1, 600000},
                       Int{"edge-window-ms", &c.edge_window_ms, 1, 600000},
                       Int{"min-frames", &min_frames, 1, 10000}, Int{"repeat-gap-ms", &c.repeat_gap_ms, 0, 600000}}) {
    if (!flags.has(f.flag)) continue;
    auto v = flags.get_int(f.flag, f.lo, f.hi);
    if (!v.ok()) return v.error();
    *f.field = *v;
  }
  c.min_frames = static_cast<int>(min_frames);
  struct Real {
    const char* flag;
    double* field;
  };
  for (const Real& f : {Real{"threshold", &c.threshold}, Real{"min-confidence", &c.min_confidence},
                        Real{"accept-support", &c.accept_support},
                        Real{"release-support", &c.release_support}}) {
    if (!flags.has(f.flag)) continue;
    auto v = flags.get_double(f.flag, 0.0, 1.0);
    if (!v.ok()) return v.error();
    *f.field = *v;
  }
  if (flags.has("weighted")) c.weight_by_confidence = true;
  Status s = ki::validate(c);
  if (!s.ok()) return Error{s.message()};
  return c;
}

}  // namespace afeis::app
