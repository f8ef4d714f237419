#include "console_settings.hpp"

#include "ids.hpp"

namespace afeis::services {

Flags console_flags() {
  Flags flags("afeis console", "[FLAGS]",
              "The topside view, in text: every camera's gesture stream, what the diver has entered and what may "
              "come next, every vehicle's status and liveliness, programs and acks, one line per change. Start it "
              "before or after the others: the durable topics bring it up to date. Ctrl-C prints a summary and "
              "exits. With --http it also serves the web console (docs/web-console.md): open the address it "
              "prints in a browser. The HTTP port has no login: never expose it beyond the boat's own network.");
  flags.value("summary-every", "S", "also print the whole picture every S seconds; 0: only at the end", "0")
      .value("duration", "S", "exit after S seconds; 0: run until stopped", "0")
      .toggle("quiet-frames", "do not print the cameras' gesture changes")
      .value("http", "ADDR:PORT",
             "serve the web console on ADDR:PORT (PORT alone: on 127.0.0.1; port 0: any free one), e.g. "
             "127.0.0.1:8080")
      .toggle("allow-abort", "with --http: the page's ABORT button sends ABORT to every vehicle (off: disabled)")
      .value("id", "ID", "the console's id, which names its ABORT programs (ID/<unix ms>)", "console");
  return flags;
}

Result<ConsoleSettings> read_console_settings(const Flags& flags) {
  ConsoleSettings s;
  AFEIS_TRY(every, flags.get_double("summary-every", 0, 86400));
  AFEIS_TRY(duration, flags.get_double("duration", 0, 1e9));
  s.summary_every_s = *every;
  s.duration_s = *duration;
  s.quiet_frames = flags.has("quiet-frames");
  s.id = *flags.get("id");
  AFEIS_CHECK(check_id(s.id, "--id"));
  if (flags.has("http")) {
    AFEIS_TRY(http, parse_http_address(*flags.get("http"), "--http"));
    s.http = *http;
  }
  s.allow_abort = flags.has("allow-abort");
  if (s.allow_abort && !s.http) return Error{"--allow-abort: only with --http (it enables the web page's ABORT button)"};
  return s;
}

}  // namespace afeis::services
