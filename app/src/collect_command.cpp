// afeis collect: a guided capture of a team's own glove data. For each
// gesture asked for it shows which gesture to make (a window with the
// gesture's picture, or the console), counts down, then keeps N camera
// frames in which the segmentation found a hand: the silhouette (the
// network's input) in DIR/<gesture>/, the camera frame in DIR/raw/<gesture>/,
// a row in DIR/labels.csv. DIR/collect.yaml records the segmentation the
// silhouettes were made with; a folder is resumed, never mixed.
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "afeis/camera/camera.hpp"
#include "afeis/common/files.hpp"
#include "afeis/common/flags.hpp"
#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"
#include "commands.hpp"
#include "highgui_window.hpp"
#include "image_files.hpp"

namespace afeis::app {
namespace {

namespace fs = std::filesystem;
namespace seg = afeis::segment;

constexpr const char* kLabelsHeader =
    "file,gesture,raw,session,seq,t_ms,time,box_x,box_y,box_w,box_h,area";
constexpr const char* kWindow = "afeis collect";

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted = true; }

// ---------------------------------------------------------------------------
// The segmentation's identity: its values written one way, hashed (FNV-1a 64).
// Comments, key order and spacing of the file do not change it; a value does.

std::string canonical(const seg::SegmentConfig& c) {
  std::ostringstream o;
  o << "color " << c.color.h_low << ' ' << c.color.h_high << ' ' << c.color.s_low << ' ' << c.color.s_high
    << ' ' << c.color.v_low << ' ' << c.color.v_high << "; blur " << c.blur_kernel << "; open "
    << c.open_kernel << "; close " << c.close_kernel << "; area " << c.min_area << ' ' << c.max_area
    << "; output " << c.output_size << "; detect " << c.detect_scale;
  return o.str();
}

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// ---------------------------------------------------------------------------
// The folder: collect.yaml, labels.csv, the images.

struct Meta {
  std::string segmentation_file;
  std::string segmentation_hash;
  std::string segmentation_values;
  std::vector<std::string> sessions;  // "N TIME CAMERA", one per run
};

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

Result<Meta> read_meta(const std::string& path) {
  AFEIS_TRY(text, read_file(path));
  Meta m;
  std::istringstream in(*text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("  - ", 0) == 0) {
      m.sessions.push_back(trim(line.substr(4)));
      continue;
    }
    const auto colon = line.find(':');
    if (colon == std::string::npos) return Error{path + ":" + std::to_string(n) + ": expected 'key: value'"};
    const std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (key == "segmentation_file") m.segmentation_file = value;
    else if (key == "segmentation_hash") m.segmentation_hash = value;
    else if (key == "segmentation") m.segmentation_values = value;
  }
  if (m.segmentation_hash.empty()) return Error{path + ": no segmentation_hash (not written by afeis collect?)"};
  return m;
}

Status write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) return Error{tmp + ": cannot write"};
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return Error{path + ": cannot write (" + ec.message() + ")"};
  return Status::Ok();
}

Status write_meta(const std::string& path, const Meta& m) {
  std::ostringstream o;
  o << "# afeis collect: the segmentation this folder's silhouettes were made with.\n"
       "# afeis collect adds to this folder only with the same segmentation values.\n"
    << "segmentation_file: " << m.segmentation_file << "\n"
    << "segmentation_hash: " << m.segmentation_hash << "\n"
    << "segmentation: " << m.segmentation_values << "\n"
    << "sessions:  # session, start (UTC), camera\n";
  for (const std::string& s : m.sessions) o << "  - " << s << "\n";
  return write_text_atomically(path, o.str());
}

struct Row {
  std::string line;     // as in labels.csv
  std::string gesture;
  int number = 0;       // the file's number: GESTURE/NNNN.png
  std::string raw;      // raw/GESTURE/NNNN.png (or .jpg)
};

std::string file_stem(int number) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", number);
  return buf;
}

// The rows of labels.csv whose silhouette exists; every image in a gesture's
// folders that no row names is removed (a capture that stopped between the
// image and its row). Rewrites labels.csv when a row was dropped.
Result<std::vector<Row>> load_rows(const std::string& dir, const std::set<std::string>& known, bool* changed) {
  std::vector<Row> rows;
  const std::string path = dir + "/labels.csv";
  *changed = false;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    AFEIS_TRY(text, read_file(path));
    std::istringstream in(*text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (n == 1) {
        if (line != kLabelsHeader) return Error{path + ":1: not afeis collect's header ('" + kLabelsHeader + "')"};
        continue;
      }
      if (line.empty()) continue;
      const auto comma = line.find(',');
      const std::string file = line.substr(0, comma);
      const auto slash = file.find('/');
      if (comma == std::string::npos || slash == std::string::npos) {
        return Error{path + ":" + std::to_string(n) + ": expected GESTURE/NNNN.png,... got '" + line + "'"};
      }
      Row r;
      r.line = line;
      r.gesture = file.substr(0, slash);
      r.number = std::atoi(file.c_str() + slash + 1);
      std::stringstream fields(line);
      std::string field;
      for (int k = 0; k < 3 && std::getline(fields, field, ','); ++k) r.raw = field;
      if (fs::exists(dir + "/" + file, ec)) {
        rows.push_back(r);
      } else {
        *changed = true;
      }
    }
  }
  // Images without a row: removed.
  std::set<std::string> named;
  for (const Row& r : rows) named.insert(r.gesture + "/" + file_stem(r.number));
  for (const std::string& g : known) {
    for (const std::string& base : {dir + "/" + g, dir + "/raw/" + g}) {
      if (!fs::is_directory(base, ec)) continue;
      for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string stem = it->path().stem().string();
        if (it->is_regular_file(ec) && named.count(g + "/" + stem) == 0) {
          fs::remove(it->path(), ec);
          *changed = true;
        }
      }
    }
  }
  return rows;
}

Status write_rows(const std::string& dir, const std::vector<Row>& rows) {
  std::string text = std::string(kLabelsHeader) + "\n";
  for (const Row& r : rows) text += r.line + "\n";
  return write_text_atomically(dir + "/labels.csv", text);
}

// ---------------------------------------------------------------------------
// Keys: from the window (cv::waitKey) and from standard input, one line a
// key ("p" + Enter). Standard input is read without blocking; one line is
// taken per check point (each camera frame), so that keys piped from a file
// act one after the other, the Nth line at the Nth frame (an empty line:
// no key).

class StdinKeys {
 public:
  std::optional<char> next() {
    fill();
    const auto nl = buffer_.find('\n');
    if (nl == std::string::npos) {
      if (!eof_ || buffer_.empty()) return std::nullopt;
      buffer_ += '\n';
      return next();
    }
    const std::string line = trim(buffer_.substr(0, nl));
    buffer_.erase(0, nl + 1);
    if (line.empty()) return '\0';  // a check point without a key
    return static_cast<char>(std::tolower(static_cast<unsigned char>(line[0])));
  }

 private:
  void fill() {
    if (eof_ || buffer_.find('\n') != std::string::npos) return;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    while (::poll(&p, 1, 0) > 0 && (p.revents & (POLLIN | POLLHUP)) != 0) {
      char buf[4096];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        eof_ = true;
        return;
      }
      buffer_.append(buf, static_cast<std::size_t>(n));
      if (buffer_.find('\n') != std::string::npos) return;
    }
  }
  std::string buffer_;
  bool eof_ = false;
};

// True when the X display $DISPLAY names can be reached: a local ":N" is a
// socket /tmp/.X11-unix/XN that accepts a connection (Qt aborts the program
// when it cannot connect, so this is checked before any window).
bool display_reachable(std::string* why) {
  const char* d = std::getenv("DISPLAY");
  if (d == nullptr || *d == '\0') {
    *why = "no $DISPLAY";
    return false;
  }
  const std::string display = d;
  if (display[0] != ':') return true;  // a remote display: trust it
  const std::string number = display.substr(1, display.find('.') - 1);
  const std::string socket_path = "/tmp/.X11-unix/X" + number;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) return true;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socket_path.c_str());
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  if (!ok) *why = "DISPLAY=" + display + " cannot be reached (" + socket_path + ")";
  return ok;
}

// ---------------------------------------------------------------------------
// The window: the gesture's picture and name, the countdown, the live camera
// with the hand's mask and box, a progress bar.

struct View {
  std::string gesture;
  int position = 0, total = 0;       // "3/50"
  int done = 0, wanted = 0;          // "12/20"
  std::string state;                 // "get ready: 3", "RECORDING", "PAUSED"
  cv::Scalar state_colour{255, 255, 255};
  const cv::Mat3b* frame = nullptr;
  std::optional<seg::Segmentation> hand;
};

cv::Mat3b draw_view(const View& v, const cv::Mat3b& thumbnail) {
  const int W = 1000, H = 600, left = 320;
  cv::Mat3b canvas(H, W, cv::Vec3b(40, 32, 24));
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(canvas, "next gesture " + std::to_string(v.position) + "/" + std::to_string(v.total),
              {24, 40}, font, 0.7, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  const cv::Rect thumb_at(32, 60, 256, 256);
  thumbnail.copyTo(canvas(thumb_at));
  cv::rectangle(canvas, thumb_at, cv::Scalar(200, 200, 200), 1);
  cv::putText(canvas, v.gesture, {32, 370}, font, 1.4, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  cv::putText(canvas, v.state, {32, 420}, font, 0.9, v.state_colour, 2, cv::LINE_AA);
  const char* keys[] = {"p  pause / resume", "r  redo this gesture", "s  skip it", "q  quit (saved)"};
  for (int i = 0; i < 4; ++i) {
    cv::putText(canvas, keys[i], {32, 470 + 24 * i}, font, 0.55, cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
  }
  // The camera, scaled into 640x480 at the right.
  const cv::Rect cam_at(left + 16, 40, 640, 480);
  if (v.frame != nullptr && !v.frame->empty()) {
    const double scale = std::min(640.0 / v.frame->cols, 480.0 / v.frame->rows);
    cv::Mat3b shown = v.frame->clone();
    if (v.hand) {
      const cv::Rect box = v.hand->box & cv::Rect(0, 0, shown.cols, shown.rows);
      if (!box.empty() && !v.hand->mask.empty()) {
        cv::Mat1b mask;
        cv::resize(v.hand->mask, mask, box.size(), 0, 0, cv::INTER_NEAREST);
        cv::Mat3b roi = shown(box);
        cv::Mat3b tint(roi.size(), cv::Vec3b(255, 255, 0));
        cv::Mat3b blended;
        cv::addWeighted(roi, 0.5, tint, 0.5, 0, blended);
        blended.copyTo(roi, mask);
      }
      cv::rectangle(shown, v.hand->box, cv::Scalar(0, 255, 0), 2);
    }
    cv::Mat3b scaled;
    cv::resize(shown, scaled, cv::Size(), scale, scale, cv::INTER_AREA);
    scaled.copyTo(canvas(cv::Rect(cam_at.x, cam_at.y, scaled.cols, scaled.rows)));
  }
  cv::rectangle(canvas, cam_at, cv::Scalar(120, 120, 120), 1);
  // The progress bar.
  const cv::Rect bar(left + 16, 540, 640, 28);
  cv::rectangle(canvas, bar, cv::Scalar(120, 120, 120), cv::FILLED);
  if (v.wanted > 0) {
    const int w = bar.width * std::min(v.done, v.wanted) / v.wanted;
    cv::rectangle(canvas, cv::Rect(bar.x, bar.y, w, bar.height), cv::Scalar(60, 200, 60), cv::FILLED);
  }
  cv::putText(canvas, std::to_string(v.done) + "/" + std::to_string(v.wanted), {bar.x + 290, bar.y + 21}, font,
              0.7, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  return canvas;
}

// ---------------------------------------------------------------------------

struct Settings {
  std::string camera_spec;
  camera::SourceOptions source;
  std::string segmentation_path;
  seg::SegmentConfig segmentation;
  std::string out;
  std::vector<std::string> gestures;
  int per_gesture = 20;
  double countdown_s = 3.0;
  bool window = false;
  std::string snapshot;  // --window-snapshot
  std::string raw_format = "png";
};

Result<cv::Size> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 ||
      h < 16 || w > 8192 || h > 8192) {
    return Error{"--size must be WIDTHxHEIGHT, each 16 to 8192 px, got '" + text + "'"};
  }
  return cv::Size(w, h);
}

Result<std::vector<std::string>> parse_gestures(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    name = trim(name);
    if (name.empty()) continue;
    if (!synth::gesture_index(name)) {
      return Error{"--gestures: unknown gesture '" + name + "' (keymaps/vocabulary.txt lists the 50)"};
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) {
      return Error{"--gestures: '" + name + "' is named twice"};
    }
    out.push_back(name);
  }
  if (out.empty()) return Error{"--gestures: no gesture named, got '" + text + "'"};
  return out;
}

class Collector {
 public:
  explicit Collector(Settings s) : s_(std::move(s)) {}

  int run() {
    // The folder: new, or one of ours made with the same segmentation.
    const std::string meta_path = s_.out + "/collect.yaml";
    const std::string hash = "fnv1a64:" + fnv1a64(canonical(s_.segmentation));
    std::error_code ec;
    Meta meta;
    if (fs::exists(meta_path, ec)) {
      auto m = read_meta(meta_path);
      if (!m.ok()) return fail("--out " + m.error().message, kExitUsage);
      meta = *m;
      if (meta.segmentation_hash != hash) {
        return fail("--out " + s_.out + " was collected with the segmentation file " + meta.segmentation_file +
                        " (" + meta.segmentation_hash + ": " + meta.segmentation_values + "), not with --segmentation " +
                        s_.segmentation_path + " (" + hash + ": " + canonical(s_.segmentation) +
                        "); silhouettes of two segmentations are not mixed: give another --out, or " +
                        meta.segmentation_file,
                    kExitUsage);
      }
    } else if (fs::exists(s_.out, ec) && !fs::is_empty(s_.out, ec)) {
      return fail("--out " + s_.out + ": a folder that is not empty and has no collect.yaml (not made by afeis "
                  "collect); give a new or empty folder",
                  kExitUsage);
    }
    if (Status st = check_output_dir(s_.out); !st.ok()) return fail("--out " + st.message(), kExitUsage);
    fs::create_directories(s_.out, ec);
    if (ec) return fail("--out " + s_.out + ": cannot create (" + ec.message() + ")", kExitUsage);

    std::set<std::string> known;
    for (const auto& g : synth::gesture_table()) known.insert(g.name);
    bool changed = false;
    auto rows = load_rows(s_.out, known, &changed);
    if (!rows.ok()) return fail("--out " + rows.error().message, kExitUsage);
    rows_ = std::move(*rows);
    if (changed) {
      if (Status st = write_rows(s_.out, rows_); !st.ok()) return fail(st.message(), kExitFailed);
    }
    session_ = static_cast<int>(meta.sessions.size()) + 1;

    auto cam = camera::open_camera(s_.camera_spec, s_.source);
    if (!cam.ok()) return fail("--camera " + cam.error().message, kExitUsage);
    camera_ = std::move(*cam);

    meta.segmentation_file = meta.segmentation_file.empty() ? s_.segmentation_path : meta.segmentation_file;
    meta.segmentation_hash = hash;
    meta.segmentation_values = canonical(s_.segmentation);
    meta.sessions.push_back(std::to_string(session_) + " " + utc_now() + " " + s_.camera_spec);
    if (Status st = write_meta(meta_path, meta); !st.ok()) return fail(st.message(), kExitFailed);
    if (Status st = write_rows(s_.out, rows_); !st.ok()) return fail(st.message(), kExitFailed);
    labels_.open(s_.out + "/labels.csv", std::ios::app);
    if (!labels_) return fail(s_.out + "/labels.csv: cannot write", kExitFailed);

    if (s_.window) {
      auto window = HighGuiWindow::open(kWindow);
      if (window.ok()) {
        window_ = std::move(*window);
      } else {
        std::cout << "no window (" << window.error().message << "): the console guides\n";
        s_.window = false;
      }
    }
    std::cout << "camera " << camera_->describe() << "\n"
              << "segmentation " << s_.segmentation_path << " (" << hash << ")\n"
              << "out " << s_.out << " (session " << session_ << ")\n"
              << "keys: p pause/resume, r redo, s skip, q quit" << (s_.window ? " (in the window, or a letter and Enter here)\n" : " (a letter and Enter)\n")
              << std::flush;

    const int total = static_cast<int>(s_.gestures.size());
    int complete = 0, skipped = 0;
    int code = kExitOk;
    for (int i = 0; i < total && !quit_; ++i) {
      const std::string& g = s_.gestures[static_cast<std::size_t>(i)];
      const int have = count(g);
      if (have >= s_.per_gesture) {
        std::cout << g << " (" << i + 1 << "/" << total << "): already complete (" << have << "/" << s_.per_gesture
                  << ")\n";
        ++complete;
        continue;
      }
      auto outcome = capture(g, i + 1, total);
      if (!outcome.ok()) {
        std::cout << std::flush;
        std::cerr << "afeis collect: " << outcome.error().message << "\n";
        code = kExitFailed;
        break;
      }
      if (*outcome == Outcome::kDone) ++complete;
      if (*outcome == Outcome::kSkipped) ++skipped;
    }
    labels_.close();
    window_.reset();
    std::cout << "\n" << complete << "/" << total << " gestures complete";
    if (skipped > 0) std::cout << ", " << skipped << " skipped";
    std::cout << "; " << rows_.size() << " images in " << s_.out << " (labels.csv)\n";
    if (complete < total) {
      std::cout << "not finished: run the same command again to continue\n";
    } else {
      std::cout << "train with: afeis train --data " << s_.out << " ...; check with: afeis eval --data " << s_.out
                << "\n";
    }
    if (!labels_ && code == kExitOk) return fail(s_.out + "/labels.csv: cannot write", kExitFailed);
    return code;
  }

 private:
  enum class Outcome { kDone, kSkipped, kQuit };

  int fail(const std::string& message, int code) {
    std::cout << std::flush;
    std::cerr << "afeis collect: " << message << "\n";
    return code;
  }

  int count(const std::string& g) const {
    return static_cast<int>(std::count_if(rows_.begin(), rows_.end(), [&](const Row& r) { return r.gesture == g; }));
  }

  int next_number(const std::string& g) const {
    int n = 0;
    for (const Row& r : rows_) {
      if (r.gesture == g) n = std::max(n, r.number);
    }
    return n + 1;
  }

  // Discards gesture g's images and rows.
  Status discard(const std::string& g) {
    std::error_code ec;
    for (const Row& r : rows_) {
      if (r.gesture != g) continue;
      fs::remove(s_.out + "/" + g + "/" + file_stem(r.number) + ".png", ec);
      if (!r.raw.empty()) fs::remove(s_.out + "/" + r.raw, ec);
    }
    rows_.erase(std::remove_if(rows_.begin(), rows_.end(), [&](const Row& r) { return r.gesture == g; }),
                rows_.end());
    labels_.close();
    AFEIS_CHECK(write_rows(s_.out, rows_));
    labels_.open(s_.out + "/labels.csv", std::ios::app);
    if (!labels_) return Error{s_.out + "/labels.csv: cannot write"};
    return Status::Ok();
  }

  // Writes one kept frame: silhouette, camera frame, row. Each image is
  // written beside the folder and renamed into it, so that a crash leaves no
  // half image where train would read it.
  Status keep(const std::string& g, const cv::Mat3b& frame, const seg::Segmentation& hand, std::int64_t t_ms) {
    const int number = next_number(g);
    const std::string stem = file_stem(number);
    const std::string sil = g + "/" + stem + ".png";
    const std::string raw = "raw/" + g + "/" + stem + "." + s_.raw_format;
    std::error_code ec;
    fs::create_directories(s_.out + "/" + g, ec);
    fs::create_directories(s_.out + "/raw/" + g, ec);
    if (ec) return Error{s_.out + "/raw/" + g + ": cannot create (" + ec.message() + ")"};
    const std::string tmp_sil = s_.out + "/.partial.png", tmp_raw = s_.out + "/.partial." + s_.raw_format;
    AFEIS_CHECK(write_image(tmp_raw, frame));
    fs::rename(tmp_raw, s_.out + "/" + raw, ec);
    if (ec) return Error{s_.out + "/" + raw + ": cannot write (" + ec.message() + ")"};
    AFEIS_CHECK(write_image(tmp_sil, hand.input));
    fs::rename(tmp_sil, s_.out + "/" + sil, ec);
    if (ec) return Error{s_.out + "/" + sil + ": cannot write (" + ec.message() + ")"};
    std::ostringstream line;
    line << sil << ',' << g << ',' << raw << ',' << session_ << ',' << seq_ << ',' << t_ms << ',' << utc_now() << ','
         << hand.box.x << ',' << hand.box.y << ',' << hand.box.width << ',' << hand.box.height << ','
         << hand.area;
    labels_ << line.str() << '\n' << std::flush;
    if (!labels_) return Error{s_.out + "/labels.csv: cannot write"};
    rows_.push_back(Row{line.str(), g, number, raw});
    return Status::Ok();
  }

  // The key of this check point: the window's, else standard input's.
  std::optional<char> key() {
    std::optional<char> k;
    if (s_.window) {
      const int c = window_->wait_key(1);
      if (c >= 0 && (c & 0xff) != 0xff) k = static_cast<char>(std::tolower(c & 0xff));
    }
    const std::optional<char> line = stdin_.next();
    if (!k && line && *line != '\0') k = line;
    if (g_interrupted) k = 'q';
    return k;
  }

  void show(const View& v) {
    if (!s_.window) return;
    auto thumb = thumbnails_.find(v.gesture);
    if (thumb == thumbnails_.end()) {
      thumb = thumbnails_.emplace(v.gesture, synth::gesture_thumbnail(*synth::gesture_index(v.gesture), 256)).first;
    }
    const cv::Mat3b canvas = draw_view(v, thumb->second);
    window_->show(canvas);
    if (!s_.snapshot.empty() && !snapshot_written_ && v.done > 0) {
      snapshot_written_ = true;
      Status st = write_image(s_.snapshot, canvas);
      std::cout << " [" << (st.ok() ? "window snapshot: " + s_.snapshot : st.message());
      if (const cv::Rect r = window_->image_rect(); !r.empty()) {
        const char* display = std::getenv("DISPLAY");
        std::cout << "; window " << r.width << "x" << r.height << " on DISPLAY=" << (display ? display : "");
      }
      std::cout << "]" << std::flush;
    }
  }

  Result<Outcome> capture(const std::string& g, int position, int total) {
    seg::Segmenter segmenter(s_.segmentation);
    const std::int64_t countdown_ms = static_cast<std::int64_t>(std::llround(s_.countdown_s * 1000.0));
    enum class Phase { kCountdown, kRecording, kPaused } phase = Phase::kCountdown;
    std::int64_t t0 = -1;  // the countdown's first frame [ms]; -1: not yet
    int shown_second = -1;
    int reported = -1;
    std::int64_t last_hand_ms = 0;
    bool warned_no_hand = false;
    auto announce = [&] {
      std::cout << "next: " << g << " (" << position << "/" << total << ")";
      const int have = count(g);
      if (have > 0) std::cout << " [" << have << " from before]";
      std::cout << std::flush;
    };
    announce();
    cv::Mat3b frame;
    for (;;) {
      if (auto k = key()) {
        switch (*k) {
          case 'p':
            if (phase == Phase::kPaused) {
              std::cout << " resumed\n";
              announce();
              phase = Phase::kCountdown;  // the diver gets ready again
              t0 = -1;
              shown_second = -1;
            } else {
              std::cout << " paused (p resumes)" << std::flush;
              phase = Phase::kPaused;
            }
            break;
          case 'r': {
            const int had = count(g);
            AFEIS_CHECK(discard(g));
            std::cout << " redo " << g << ": " << had << " images discarded\n";
            announce();
            phase = Phase::kCountdown;
            t0 = -1;
            shown_second = -1;
            reported = -1;
            break;
          }
          case 's':
            std::cout << " skipped (" << count(g) << "/" << s_.per_gesture << ")\n";
            return Outcome::kSkipped;
          case 'q':
            std::cout << (g_interrupted ? " interrupted" : " quit") << " (" << count(g) << "/" << s_.per_gesture
                      << " of " << g << " kept)\n";
            quit_ = true;
            return Outcome::kQuit;
          default:
            std::cout << " [key '" << *k << "': p pause, r redo, s skip, q quit]" << std::flush;
        }
      }
      std::int64_t t_ms = 0;
      auto got = camera_->read(&frame, &t_ms, std::chrono::milliseconds(50));
      if (!got.ok()) return Error{"--camera " + got.error().message};
      if (*got == camera::ReadStatus::kEnd) {
        std::cout << "\n";
        return Error{"--camera " + s_.camera_spec + ": the camera ended during " + g + " (" +
                     std::to_string(count(g)) + "/" + std::to_string(s_.per_gesture) +
                     "); run again with the same --out to continue"};
      }
      if (*got == camera::ReadStatus::kNotYet) continue;
      ++seq_;
      View v;
      v.gesture = g;
      v.position = position;
      v.total = total;
      v.wanted = s_.per_gesture;
      v.done = count(g);
      v.frame = &frame;
      if (phase == Phase::kPaused) {
        v.state = "PAUSED (p resumes)";
        v.state_colour = cv::Scalar(0, 200, 255);
        show(v);
        continue;
      }
      if (phase == Phase::kCountdown) {
        if (t0 < 0) t0 = t_ms;
        const std::int64_t left = countdown_ms - (t_ms - t0);
        if (left > 0) {
          const int second = static_cast<int>((left + 999) / 1000);
          if (second != shown_second) {
            std::cout << (shown_second < 0 ? " in " : " ") << second << ".." << std::flush;
            shown_second = second;
          }
          v.state = "get ready: " + std::to_string(second);
          v.state_colour = cv::Scalar(0, 220, 255);
          show(v);
          continue;
        }
        phase = Phase::kRecording;
        last_hand_ms = t_ms;
        warned_no_hand = false;
        std::cout << " recording " << count(g) << "/" << s_.per_gesture << std::flush;
        reported = count(g);
      }
      // Recording: keep the frame when the segmentation finds a hand.
      v.hand = segmenter.run(frame);
      if (v.hand) {
        AFEIS_CHECK(keep(g, frame, *v.hand, t_ms));
        last_hand_ms = t_ms;
      } else if (!warned_no_hand && t_ms - last_hand_ms > 3000) {
        std::cout << " [no hand for 3 s: is the glove in view? (afeis calibrate)]" << std::flush;
        warned_no_hand = true;
      }
      const int have = count(g);
      v.done = have;
      v.state = "RECORDING";
      v.state_colour = cv::Scalar(60, 60, 255);
      show(v);
      const int step = std::max(1, s_.per_gesture / 4);
      if (have != reported && (have % step == 0 || have >= s_.per_gesture)) {
        std::cout << " ... " << have << "/" << s_.per_gesture << std::flush;
        reported = have;
      }
      if (have >= s_.per_gesture) {
        std::cout << " done\n";
        return Outcome::kDone;
      }
    }
  }

  Settings s_;
  std::unique_ptr<camera::FrameSource> camera_;
  std::vector<Row> rows_;
  std::ofstream labels_;
  StdinKeys stdin_;
  std::map<std::string, cv::Mat3b> thumbnails_;
  std::unique_ptr<HighGuiWindow> window_;  // while s_.window
  int session_ = 1;
  std::int64_t seq_ = 0;  // camera frames read this session
  bool quit_ = false;
  bool snapshot_written_ = false;
};

}  // namespace

int run_collect(const std::vector<std::string>& args) {
  Flags flags(
      "afeis collect", "--camera SPEC --segmentation FILE --out DIR [--gestures LIST] [--per-gesture N]",
      "A guided capture of your own glove, camera and hands. For each gesture of\n"
      "--gestures it says which gesture to make next (a window with the gesture's\n"
      "picture, its name and a countdown when a display is there; on the console\n"
      "otherwise: 'next: A (3/50) in 3.. 2.. 1.. recording 0/20 ... 20/20 done'),\n"
      "then keeps --per-gesture camera frames in which the segmentation found a hand,\n"
      "and moves on.\n\n"
      "Keys (in the window, or a letter and Enter on the console; one line of\n"
      "standard input is read per camera frame, an empty line is no key):\n"
      "  p  pause / resume (resuming counts down again)\n"
      "  r  redo the current gesture: its images are discarded\n"
      "  s  skip the current gesture (it stays incomplete)\n"
      "  q  quit; everything kept so far is saved (Ctrl-C does the same)\n\n"
      "DIR, as `afeis train --data DIR` and `afeis eval --data DIR` read it:\n"
      "  DIR/<gesture>/NNNN.png      the silhouettes, the network's input\n"
      "  DIR/raw/<gesture>/NNNN.png  the camera frames, to segment again later\n"
      "                              (afeis train --data DIR/raw --segmentation NEW)\n"
      "  DIR/labels.csv              one row per image (docs/recognition.md)\n"
      "  DIR/collect.yaml            the segmentation's hash, the sessions' cameras\n"
      "Resume: run the same command again. Complete gestures are skipped, a partial\n"
      "one keeps its images and is completed. DIR is refused when it was collected\n"
      "with other segmentation values. Exit 0 when done or quit, 1 when the camera\n"
      "fails or ends first, 2 for bad flags or an unusable DIR.");
  flags.value("camera", "SPEC", "the camera: v4l2:/dev/video0, bluerov:5600, file:PATH, folder:DIR, synthetic:SCRIPT (required)")
      .value("segmentation", "FILE", "the segmentation configuration, YAML (afeis calibrate writes one) (required)")
      .value("out", "DIR", "the folder to write, new or one to resume (required)")
      .value("gestures", "LIST", "comma-separated gesture names (default: the 50 of keymaps/vocabulary.txt)")
      .value("per-gesture", "N", "images kept per gesture", "20")
      .value("countdown", "S", "seconds to get ready before each gesture is recorded", "3")
      .toggle("headless", "no window even when $DISPLAY is set: the console guides")
      .value("size", "WxH", "camera frame size asked for [px]", "640x480")
      .value("fps", "F", "camera frames per second asked for", "30")
      .toggle("unpaced", "file, folder and synthetic cameras: every frame as fast as it is read, not at --fps")
      .value("raw-format", "png|jpg", "the camera frames' files: lossless PNG or JPEG (smaller)", "png")
      .value("window-snapshot", "PNG", "for tests and docs: write the window's image once recording has begun");
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  for (const char* required : {"camera", "segmentation", "out"}) {
    if (!flags.has(required)) return flags.usage_error(std::string("missing --") + required);
  }
  Settings s;
  s.camera_spec = *flags.get("camera");
  s.segmentation_path = *flags.get("segmentation");
  auto config = seg::read_segment_config(s.segmentation_path);
  if (!config.ok()) return flags.usage_error("--segmentation " + config.error().message);
  s.segmentation = *config;
  s.out = *flags.get("out");
  if (flags.has("gestures")) {
    auto g = parse_gestures(*flags.get("gestures"));
    if (!g.ok()) return flags.usage_error(g.error().message);
    s.gestures = *g;
  } else {
    for (const auto& g : synth::gesture_table()) s.gestures.push_back(g.name);
  }
  auto per = flags.get_int("per-gesture", 1, 100000);
  if (!per.ok()) return flags.usage_error(per.error().message);
  s.per_gesture = static_cast<int>(*per);
  auto countdown = flags.get_double("countdown", 0.0, 60.0);
  if (!countdown.ok()) return flags.usage_error(countdown.error().message);
  s.countdown_s = *countdown;
  auto size = parse_size(*flags.get("size"));
  if (!size.ok()) return flags.usage_error(size.error().message);
  auto fps = flags.get_double("fps", 1.0, 240.0);
  if (!fps.ok()) return flags.usage_error(fps.error().message);
  s.source.width = size->width;
  s.source.height = size->height;
  s.source.fps = *fps;
  s.source.realtime = !flags.has("unpaced");
  s.source.on_warning = [](const std::string& w) { std::cerr << "afeis collect: " << w << "\n"; };
  s.raw_format = *flags.get("raw-format");
  if (s.raw_format != "png" && s.raw_format != "jpg") {
    return flags.usage_error("--raw-format must be 'png' or 'jpg', got '" + s.raw_format + "'");
  }
  if (flags.has("window-snapshot")) {
    s.snapshot = *flags.get("window-snapshot");
    if (Status st = check_image_output(s.snapshot); !st.ok()) return flags.usage_error("--window-snapshot " + st.message());
  }
  std::string why;
  s.window = !flags.has("headless") && display_reachable(&why);
  if (!flags.has("headless") && !s.window) std::cout << "no window (" << why << "): the console guides\n";
  if (!s.snapshot.empty() && !s.window) {
    return flags.usage_error("--window-snapshot needs the window (a reachable $DISPLAY, no --headless): " +
                             (flags.has("headless") ? std::string("--headless given") : why));
  }

  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return Collector(std::move(s)).run();
}

}  // namespace afeis::app
