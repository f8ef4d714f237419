#include "console_settings.hpp"

namespace afeis::services {

Flags console_flags() {
  Flags flags("afeis console", "[FLAGS]",
              "The topside view, in text: every camera's gesture stream, what the diver has entered and what may "
              "come next, every vehicle's status and liveliness, programs and acks, one line per change. Start it "
              "before or after the others: the durable topics bring it up to date. Ctrl-C prints a summary and "
              "exits.");
  flags.value("summary-every", "S", "also print the whole picture every S seconds; 0: only at the end", "0")
      .value("duration", "S", "exit after S seconds; 0: run until stopped", "0")
      .toggle("quiet-frames", "do not print the cameras' gesture changes");
  return flags;
}

Result<ConsoleSettings> read_console_settings(const Flags& flags) {
  ConsoleSettings s;
  AFEIS_TRY(every, flags.get_double("summary-every", 0, 86400));
  AFEIS_TRY(duration, flags.get_double("duration", 0, 1e9));
  s.summary_every_s = *every;
  s.duration_s = *duration;
  s.quiet_frames = flags.has("quiet-frames");
  return s;
}

}  // namespace afeis::services
