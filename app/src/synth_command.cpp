// afeis synth: the synthetic diver's files. `dataset` writes labelled
// training frames, `video` renders a gesture script, `sheet` draws the 50
// gestures as a thumbnail sheet.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "afeis/synth/dataset.hpp"
#include "afeis/synth/hand_render.hpp"
#include "afeis/synth/script.hpp"
#include "commands.hpp"
#include "afeis/common/files.hpp"
#include "afeis/common/flags.hpp"
#include "cli_util.hpp"
#include "image_files.hpp"

namespace afeis::app {
namespace {

namespace sy = afeis::synth;

// The config's size and glove colour from --size and --glove.
Result<sy::SynthConfig> scene_config(const Flags& flags) {
  sy::SynthConfig c;
  auto size = parse_size("size", *flags.get("size"));
  if (!size.ok()) return size.error();
  c.width = size->width;
  c.height = size->height;
  const std::string glove = *flags.get("glove");
  if (glove == "orange") {
    c.glove = sy::kOrangeGlove;
  } else if (glove == "green") {
    c.glove = sy::kGreenGlove;
  } else {
    return Error{"--glove must be 'orange' or 'green', got '" + glove + "'"};
  }
  // Another team's diver: a glove of another hue, hands of other size, a lens.
  if (flags.has("glove-hue")) {
    auto hue = flags.get_double("glove-hue", 0.0, 360.0);
    if (!hue.ok()) return hue.error();
    c.glove.h = *hue;
  }
  // --hand-scale etc. multiply both ends of the scene's range.
  for (const auto& [flag, range] : {std::pair{"hand-scale", &c.hand_scale}, std::pair{"finger-scale", &c.finger_scale},
                                    std::pair{"girth-scale", &c.girth_scale}}) {
    if (!flags.has(flag)) continue;
    auto k = flags.get_double(flag, 0.5, 2.0);
    if (!k.ok()) return k.error();
    *range = {range->lo * *k, range->hi * *k};
  }
  if (flags.has("camera-fov")) {
    auto fov = flags.get_double("camera-fov", 20.0, 150.0);
    if (!fov.ok()) return fov.error();
    c.horizontal_fov_deg = *fov;
  }
  return c;
}

// The diver's glove, hands and camera (read back by the scene's settings above).
void add_diver_flags(Flags& flags) {
  flags.value("glove", "COLOUR", "glove colour: orange or green", "orange")
      .value("glove-hue", "DEG", "the glove's hue instead of the colour's [deg, 0-360] (its saturation and value kept)")
      .value("hand-scale", "X", "hand lengths times X (the drawn range 0.9-1.1 scaled)", "1")
      .value("finger-scale", "X", "finger lengths times X on top of --hand-scale", "1")
      .value("girth-scale", "X", "widths and radii (a thicker glove) times X on top of --hand-scale", "1")
      .value("camera-fov", "DEG", "the lens's horizontal field of view [deg] (default: the camera's ~60)");
}

int run_dataset(const std::vector<std::string>& args) {
  Flags flags("afeis synth dataset", "--out DIR --per-class N --seed S [--size WxH] [--threads T]",
              "Writes N camera frames of each of the 50 gestures as DIR/<gesture>/<k>.png and\n"
              "DIR/labels.csv: per image its file, the glove's box [px] and every nuisance\n"
              "drawn (docs/synthetic-diver.md lists them). Image i is drawn from (seed, i)\n"
              "alone: the same seed gives the same files whatever --threads. Progress goes\n"
              "to standard error.");
  flags.value("out", "DIR", "output directory (required)")
      .value("per-class", "N", "images per gesture (required)")
      .value("seed", "S", "random seed (required)")
      .value("size", "WxH", "frame size [px]", "640x480")
      .value("threads", "T", "rendering threads; 0: every core", "0")
      .value("format", "png|jpg", "image files: lossless PNG, or JPEG q95 (15x faster to write)", "png");
  add_diver_flags(flags);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  for (const char* required : {"out", "per-class", "seed"}) {
    if (!flags.has(required)) return flags.usage_error(std::string("missing --") + required);
  }
  auto per_class = flags.get_int("per-class", 1, 1000000);
  if (!per_class.ok()) return flags.usage_error(per_class.error().message);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  if (!seed.ok()) return flags.usage_error(seed.error().message);
  auto threads = flags.get_int("threads", 0, 256);
  if (!threads.ok()) return flags.usage_error(threads.error().message);
  auto config = scene_config(flags);
  if (!config.ok()) return flags.usage_error(config.error().message);

  sy::DatasetOptions o;
  o.out_dir = *flags.get("out");
  o.per_class = static_cast<int>(*per_class);
  o.seed = static_cast<std::uint64_t>(*seed);
  o.threads = static_cast<int>(*threads);
  o.config = *config;
  o.format = *flags.get("format");
  if (o.format != "png" && o.format != "jpg") {
    return flags.usage_error("--format must be 'png' or 'jpg', got '" + o.format + "'");
  }
  // Before the first frame is drawn: an unusable --out is found now.
  if (Status s = check_output_dir(o.out_dir); !s.ok()) return flags.usage_error("--out " + s.message());
  Progress progress("afeis synth dataset");
  o.progress = [&progress](std::int64_t done, std::int64_t total) { progress(done, total); };
  auto summary = sy::write_dataset(o);
  if (!summary.ok()) {
    std::cerr << "afeis synth dataset: " << summary.error().message << "\n";
    return kExitFailed;
  }
  std::printf("%s: %lld images in %.1f s (%.0f images/s)\n", o.out_dir.c_str(),
              static_cast<long long>(summary->images), summary->seconds,
              summary->seconds > 0 ? static_cast<double>(summary->images) / summary->seconds : 0.0);
  return kExitOk;
}

int run_video(const std::vector<std::string>& args) {
  Flags flags("afeis synth video", "--script FILE --out FILE.avi [--fps 30] [--size WxH] [--seed S]",
              "Renders a gesture script (docs/synthetic-diver.md: 'GESTURE [HOLD [TRANSITION]]'\n"
              "per line) as the diver signing it underwater: holds, transient hands between\n"
              "gestures, sway, now and then the hand out of sight. --out ending in .avi writes\n"
              "an MJPG video; any other --out is a directory of PNG (or BMP) frames. Beside\n"
              "it, OUT.truth.csv has each frame's ground truth (frame,t_ms,label,step).");
  flags.value("script", "FILE", "the gesture script (required)")
      .value("out", "FILE.avi", "the video, or a directory for the frames (required)")
      .value("frames", "FORMAT",
             "a directory's image format: png, or bmp (uncompressed: a folder: camera reads it at almost no "
             "cost, as a raw camera's frames)",
             "png")
      .value("fps", "F", "frames per second", "30")
      .value("size", "WxH", "frame size [px]", "640x480")
      .value("seed", "S", "random seed: scene, sway, hidden moments", "1")
      .value("hidden", "P", "chance of a hidden moment between two gestures", "0.1");
  add_diver_flags(flags);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  for (const char* required : {"script", "out"}) {
    if (!flags.has(required)) return flags.usage_error(std::string("missing --") + required);
  }
  auto fps = flags.get_double("fps", 1.0, 240.0);
  if (!fps.ok()) return flags.usage_error(fps.error().message);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  if (!seed.ok()) return flags.usage_error(seed.error().message);
  auto hidden = flags.get_double("hidden", 0.0, 1.0);
  if (!hidden.ok()) return flags.usage_error(hidden.error().message);
  auto config = scene_config(flags);
  if (!config.ok()) return flags.usage_error(config.error().message);
  auto script = sy::read_script(*flags.get("script"));
  if (!script.ok()) return flags.usage_error(script.error().message);

  sy::ScriptOptions so;
  so.fps = *fps;
  so.seed = static_cast<std::uint64_t>(*seed);
  so.hidden_probability = *hidden;
  const std::string out = *flags.get("out");
  const std::string frames_format = *flags.get("frames");
  if (frames_format != "png" && frames_format != "bmp") {
    return flags.usage_error("--frames '" + frames_format + "': want png or bmp");
  }
  // Before the first frame is drawn: the video (or frame folder) and its
  // ground truth beside it; the writer makes missing folders.
  const bool avi = out.size() >= 4 && out.compare(out.size() - 4, 4, ".avi") == 0;
  if (Status s = avi ? check_output_file(out, Folders::kCreated) : check_output_dir(out); !s.ok()) {
    return flags.usage_error("--out " + s.message());
  }
  if (Status s = check_output_file(out + ".truth.csv", Folders::kCreated); !s.ok()) {
    return flags.usage_error("--out " + s.message());
  }
  if (avi && flags.has("frames")) return flags.usage_error("--frames is for a directory --out, not a .avi video");
  auto frames = sy::write_script_frames(*script, so, *config, out, "",
                                        frames_format == "bmp" ? sy::FrameFormat::kBmp : sy::FrameFormat::kPng);
  if (!frames.ok()) {
    std::cerr << "afeis synth video: " << frames.error().message << "\n";
    return kExitFailed;
  }
  std::printf("%s: %d frames (%.1f s at %g fps); ground truth in %s.truth.csv\n", out.c_str(), *frames,
              *frames / *fps, *fps, out.c_str());
  return kExitOk;
}

int run_sheet(const std::vector<std::string>& args) {
  Flags flags("afeis synth sheet", "--out FILE.png [--thumb PX] [--columns N]",
              "Draws the 50 gestures as a labelled thumbnail sheet (docs/gestures.md).");
  flags.value("out", "FILE.png", "the image to write (required)")
      .value("thumb", "PX", "thumbnail size [px]", "128")
      .value("columns", "N", "thumbnails per row", "10");
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  if (!flags.has("out")) return flags.usage_error("missing --out");
  auto thumb = flags.get_int("thumb", 32, 512);
  if (!thumb.ok()) return flags.usage_error(thumb.error().message);
  auto columns = flags.get_int("columns", 1, 50);
  if (!columns.ok()) return flags.usage_error(columns.error().message);
  const std::string out = *flags.get("out");
  if (Status s = check_image_output(out); !s.ok()) return flags.usage_error("--out " + s.message());
  const cv::Mat3b sheet = sy::gesture_sheet(static_cast<int>(*thumb), static_cast<int>(*columns));
  if (Status s = write_image(out, sheet); !s.ok()) {
    std::cerr << "afeis synth sheet: " << s.message() << "\n";
    return kExitFailed;
  }
  std::printf("%s: %dx%d\n", out.c_str(), sheet.cols, sheet.rows);
  return kExitOk;
}

}  // namespace

int run_synth(const std::vector<std::string>& args) {
  return run_tool("afeis synth", "The synthetic diver: a gloved hand signing underwater, rendered.",
                  {{"dataset", "labelled training frames: --out DIR --per-class N --seed S [--size WxH]", run_dataset},
                   {"video", "a gesture script as a video: --script FILE --out FILE.avi [--fps 30]", run_video},
                   {"sheet", "the 50 gestures as a thumbnail sheet: --out FILE.png", run_sheet}},
                  args);
}

}  // namespace afeis::app
