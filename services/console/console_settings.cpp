#include "console_settings.hpp"

#include <filesystem>

#include "afeis/common/text_file.hpp"
#include "ids.hpp"

namespace afeis::services {

namespace {

// The token of --token-file: the file's one line, without surrounding space.
Result<std::string> read_token_file(const std::string& path) {
  auto text = read_text_file(path, "token file");
  if (!text.ok()) return Error{"--token-file " + text.error().message};
  std::string t = *text;
  const auto first = t.find_first_not_of(" \t\n");
  const auto last = t.find_last_not_of(" \t\n");
  t = first == std::string::npos ? "" : t.substr(first, last - first + 1);
  if (t.size() < 16 || t.find_first_of(" \t\n") != std::string::npos) {
    return Error{"--token-file " + path + ": the token must be one line of at least 16 characters without spaces "
                 "(got " + std::to_string(t.size()) + " characters)"};
  }
  return t;
}

// A --tls directory: its cert.pem and key.pem must be there.
Result<std::string> check_tls_dir(const std::string& dir) {
  std::error_code ec;
  for (const char* f : {"cert.pem", "key.pem"}) {
    const std::string path = dir + "/" + f;
    if (!std::filesystem::is_regular_file(path, ec)) {
      return Error{"--tls " + dir + ": no " + f + " (a directory made by 'afeis security issue SEC --role web "
                   "--name ADDR': SEC/web/ADDR)"};
    }
  }
  return dir;
}

}  // namespace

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
      .value("id", "ID", "the console's id, which names its ABORT programs (ID/<unix ms>)", "console")
      .value("token-file", "FILE",
             "with --allow-abort: the page's ABORT needs the token in FILE (one line, at least 16 characters; "
             "'afeis security init' writes DIR/web-token)")
      .value("tls", "DIR",
             "with --http: serve HTTPS with DIR/cert.pem and DIR/key.pem ('afeis security issue SEC --role web "
             "--name ADDR' makes SEC/web/ADDR)");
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
  if (flags.has("token-file")) {
    if (!s.allow_abort) return Error{"--token-file: only with --allow-abort (the token guards the ABORT button)"};
    AFEIS_TRY(token, read_token_file(*flags.get("token-file")));
    s.token = *token;
  }
  if (flags.has("tls")) {
    if (!s.http) return Error{"--tls: only with --http"};
    AFEIS_TRY(dir, check_tls_dir(*flags.get("tls")));
    s.tls_dir = *dir;
  }
  return s;
}

}  // namespace afeis::services
