// afeis calibrate: the glove's colour range from a sample image.
#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/segment/segmentation.hpp"
#include "commands.hpp"
#include "afeis/common/files.hpp"
#include "afeis/common/flags.hpp"
#include "image_files.hpp"

namespace afeis::app {

namespace seg = afeis::segment;

namespace {

// "x,y,w,h" → a rectangle; nullopt when malformed.
std::optional<cv::Rect> parse_roi(const std::string& text) {
  std::istringstream in(text);
  int v[4];
  char c1 = 0, c2 = 0, c3 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' || c3 != ',' ||
      v[2] <= 0 || v[3] <= 0 || !(in >> std::ws).eof()) {
    return std::nullopt;
  }
  return cv::Rect(v[0], v[1], v[2], v[3]);
}

}  // namespace

int run_calibrate(const std::vector<std::string>& args) {
  Flags flags("afeis calibrate", "--image IMG --out glove.yaml [--roi x,y,w,h] [--preview out.png]",
              "Computes the glove's colour range (HSV, robust percentiles of the saturated\n"
              "pixels of the dominant hue; a red glove's range wraps through hue 0) from a\n"
              "sample image, and writes a segmentation configuration with it. --preview\n"
              "writes the image beside the mask that range gives, with the hand's box.");
  flags.value("image", "IMG", "a camera image of the glove (required)")
      .value("out", "FILE", "the segmentation configuration to write, YAML (required)")
      .value("roi", "x,y,w,h", "the part of the image the glove fills (default: all of it)")
      .value("preview", "PNG", "write the mask beside the image")
      .value("config", "FILE", "start from this configuration (kernels, areas)");
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  if (!flags.has("image") || !flags.has("out")) return flags.usage_error("--image and --out are required");
  const std::string image_path = *flags.get("image");
  auto read = read_colour_image(image_path);
  if (!read.ok()) return flags.usage_error("--image " + read.error().message);
  const cv::Mat3b image = *read;
  cv::Rect roi;
  if (flags.has("roi")) {
    auto r = parse_roi(*flags.get("roi"));
    if (!r) return flags.usage_error("--roi must be x,y,w,h (whole numbers, w and h > 0), got '" + *flags.get("roi") + "'");
    roi = *r;
  }
  seg::SegmentConfig config;
  if (flags.has("config")) {
    auto c = seg::read_segment_config(*flags.get("config"));
    if (!c.ok()) return flags.usage_error("--config " + c.error().message);
    config = c.value();
  }
  // Both outputs before anything is written: a bad --preview must not leave
  // a configuration written and then fail.
  if (Status s = check_output_file(*flags.get("out")); !s.ok()) return flags.usage_error("--out " + s.message());
  if (flags.has("preview")) {
    if (Status s = check_image_output(*flags.get("preview")); !s.ok()) {
      return flags.usage_error("--preview " + s.message());
    }
  }
  auto range = seg::calibrate(image, roi);
  if (!range.ok()) {
    std::cerr << "afeis calibrate: " << image_path << ": " << range.error().message << "\n";
    return kExitFailed;
  }
  config.color = range.value();
  Status written = seg::write_segment_config(config, *flags.get("out"));
  if (!written.ok()) {
    std::cerr << "afeis calibrate: " << written.message() << "\n";
    return kExitFailed;
  }
  const seg::ColorRange& r = config.color;
  std::cout << "glove colour: h " << r.h_low << ".." << r.h_high << (r.h_low > r.h_high ? " (wraps)" : "")
            << ", s " << r.s_low << ".." << r.s_high << ", v " << r.v_low << ".." << r.v_high << "\n";
  auto hand = seg::segment_reference(image, config);
  std::cout << (hand ? "hand found at " + std::to_string(hand->box.x) + "," + std::to_string(hand->box.y) +
                           " " + std::to_string(hand->box.width) + "x" + std::to_string(hand->box.height)
                     : std::string("no hand found with this range")) << "\n";
  std::cout << "wrote " << *flags.get("out") << "\n";
  if (flags.has("preview")) {
    cv::Mat hsv;
    cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
    cv::Mat3b mask3(image.size());
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
        const std::uint8_t on = r.contains(p[0], p[1], p[2]) ? 255 : 0;
        mask3(y, x) = cv::Vec3b(on, on, on);
      }
    }
    if (hand) cv::rectangle(mask3, hand->box, cv::Scalar(0, 0, 255), 2);
    cv::Mat preview;
    cv::hconcat(image, mask3, preview);
    if (Status s = write_image(*flags.get("preview"), preview); !s.ok()) {
      std::cerr << "afeis calibrate: " << s.message() << "\n";
      return kExitFailed;
    }
    std::cout << "wrote " << *flags.get("preview") << "\n";
  }
  return hand ? kExitOk : kExitFailed;
}

}  // namespace afeis::app
