// Small pieces the afeis subcommands share: a frame size flag and a progress
// line for long jobs.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::app {

// "640x480" → (640, 480), each side in [16, 8192].
inline Result<cv::Size> parse_size(const std::string& flag, const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 16 || h < 16 || w > 8192 || h > 8192) {
    return Error{"--" + flag + " must be WIDTHxHEIGHT, each 16 to 8192 px, got '" + text + "'"};
  }
  return cv::Size(w, h);
}

// A progress bar on a terminal; elsewhere (logs, CI) a plain line every 10 %.
class Progress {
 public:
  explicit Progress(std::string what) : what_(std::move(what)), tty_(::isatty(STDERR_FILENO) == 1) {}
  void operator()(std::int64_t done, std::int64_t total) {
    if (total <= 0) return;
    const int percent = static_cast<int>(100 * done / total);
    if (tty_) {
      const int width = 30, filled = static_cast<int>(width * done / total);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(width, '.');
      std::fprintf(stderr, "\r%s [%s] %3d%%  %lld/%lld", what_.c_str(), bar.c_str(), percent,
                   static_cast<long long>(done), static_cast<long long>(total));
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    } else if (percent >= next_percent_ || done == total) {
      std::fprintf(stderr, "%s: %lld/%lld (%d%%)\n", what_.c_str(), static_cast<long long>(done),
                   static_cast<long long>(total), percent);
      next_percent_ = (percent / 10 + 1) * 10;
    }
  }

 private:
  std::string what_;
  bool tty_;
  int next_percent_ = 0;
};

}  // namespace afeis::app
