// The whole per-frame path, camera frame → class, by stage, at 320×240,
// 640×480 and 1280×720, with accuracy at each resolution: the paper's figure
// of time and accuracy against camera resolution. Runs, in the same process
// on the same frames:
//   reference — the paper's steps the obvious way: full-resolution HSV
//               conversion, inRange, blur, opening, closing, largest region,
//               crop and resize (segment_reference), then cv::dnn on the
//               model exported as Darknet;
//   ours      — the fast segmenter (colour lookup table, hand found at
//               reduced resolution, cropped from full resolution, the hand
//               followed from frame to frame) and our
//               Classifier (binary first layer through tables).
// One thread each. Prints a table and the ratio reference / ours per
// resolution, and writes the plot to frame_path.png (--png FILE).
//
//   build/bench/frame_path_bench [--model MODEL] [--frames N] [--png FILE]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/export.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

struct Row {
  cv::Size size;
  int frames = 0;
  double ref_segment = 0, ref_network = 0, ours_segment = 0, ours_network = 0;  // mean [ms]
  double ref_accuracy = 0, ours_accuracy = 0;  // share of frames with the right class
  afeis::segment::ReferenceStages ref_stages;   // the reference's segmentation by stage, summed [ms]
};

int argmax(const float* p, int k) { return static_cast<int>(std::max_element(p, p + k) - p); }

}  // namespace

int main(int argc, char** argv) {
  std::string model_path = afeis::pipeline::default_model_path();
  std::string png = "frame_path.png";
  int frames = 500;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--model" && i + 1 < argc) model_path = argv[++i];
    else if (a == "--frames" && i + 1 < argc) frames = std::max(50, std::atoi(argv[++i]));
    else if (a == "--png" && i + 1 < argc) png = argv[++i];
    else {
      std::fprintf(stderr, "usage: frame_path_bench [--model MODEL] [--frames N] [--png FILE]\n");
      return 2;
    }
  }
  auto model = afeis::cnn::load_model(model_path);
  if (!model.ok()) {
    std::fprintf(stderr, "frame_path_bench: %s\n", model.error().message.c_str());
    return 1;
  }
  auto cfg = afeis::cnn::darknet_cfg(model->network);
  auto weights = afeis::cnn::darknet_weights(model->network);
  if (!cfg.ok() || !weights.ok()) {
    std::fprintf(stderr, "frame_path_bench: cannot export the model for cv::dnn\n");
    return 1;
  }
  cv::setNumThreads(1);
  cv::dnn::Net dnn = cv::dnn::readNetFromDarknet(cfg->data(), cfg->size(),
                                                 reinterpret_cast<const char*>(weights->data()), weights->size());
  dnn.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  // The gestures drawn: the vocabulary (the network may have one more
  // output, the reject class).
  const int k = static_cast<int>(afeis::synth::gesture_table().size());
  const afeis::segment::SegmentConfig seg;
  std::vector<Row> rows;
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(1280, 720)}) {
    afeis::synth::SynthConfig sc;
    sc.width = size.width;
    sc.height = size.height;
    afeis::synth::SceneRenderer renderer(sc);
    afeis::synth::FrameScratch scratch;
    // Frames first (the camera's work is not timed), then each path over them.
    std::vector<cv::Mat3b> images(static_cast<std::size_t>(frames));
    std::vector<int> truth(images.size());
    for (int i = 0; i < frames; ++i) {
      truth[static_cast<std::size_t>(i)] = i % k;
      auto p = afeis::synth::draw_frame_params(sc, i % k, 777, static_cast<std::uint64_t>(i));
      p.visible = true;
      if (auto st = renderer.render(p, &scratch, &images[static_cast<std::size_t>(i)]); !st.ok()) {
        std::fprintf(stderr, "frame_path_bench: frame %d: %s\n", i, st.message().c_str());
        return 1;
      }
    }
    Row r;
    r.size = size;
    r.frames = frames;
    int ref_right = 0, ours_right = 0;
    for (int i = 0; i < frames; ++i) {  // reference
      const auto t0 = Clock::now();
      auto hand = afeis::segment::segment_reference(images[static_cast<std::size_t>(i)], seg, &r.ref_stages);
      const auto t1 = Clock::now();
      r.ref_segment += ms(t0, t1);
      if (!hand) continue;
      cv::Mat blob;
      hand->input.convertTo(blob, CV_32F, 1.0 / 255);
      blob = blob.reshape(1, {1, 1, blob.rows, blob.cols});
      dnn.setInput(blob);
      cv::Mat out = dnn.forward();
      r.ref_network += ms(t1, Clock::now());
      ref_right += argmax(out.ptr<float>(), k) == truth[static_cast<std::size_t>(i)];
    }
    afeis::segment::Segmenter fast(seg);
    afeis::cnn::Classifier classifier(model->network);
    for (int i = 0; i < frames; ++i) {  // ours
      const auto t0 = Clock::now();
      // As the recognizer runs it: a camera's frames, 15 a second, the hand followed.
      auto hand = fast.run(images[static_cast<std::size_t>(i)], static_cast<std::int64_t>(i) * 66);
      const auto t1 = Clock::now();
      r.ours_segment += ms(t0, t1);
      if (!hand) continue;
      const float* p = classifier.classify(hand->input.ptr<std::uint8_t>(), static_cast<int>(hand->input.step));
      r.ours_network += ms(t1, Clock::now());
      ours_right += argmax(p, k) == truth[static_cast<std::size_t>(i)];
    }
    afeis::segment::ReferenceStages& st = r.ref_stages;
    for (double* v : {&r.ref_segment, &r.ref_network, &r.ours_segment, &r.ours_network, &st.hsv_ms, &st.range_ms,
                      &st.clean_ms, &st.region_ms, &st.input_ms}) {
      *v /= frames;
    }
    r.ref_accuracy = static_cast<double>(ref_right) / frames;
    r.ours_accuracy = static_cast<double>(ours_right) / frames;
    rows.push_back(r);
  }

  std::printf("per-frame path, one thread, %d synthetic frames per resolution, model %s\n", frames,
              model_path.c_str());
  std::printf("%-10s | %-29s | %-29s | %7s\n", "", "reference (OpenCV + cv::dnn)", "ours", "");
  std::printf("%-10s | %8s %8s %8s %5s | %8s %8s %8s %5s | %7s\n", "resolution", "seg ms", "net ms", "total", "acc",
              "seg ms", "net ms", "total", "acc", "speedup");
  for (const Row& r : rows) {
    const double ref = r.ref_segment + r.ref_network, ours = r.ours_segment + r.ours_network;
    std::printf("%4dx%-5d | %8.3f %8.3f %8.3f %5.3f | %8.3f %8.3f %8.3f %5.3f | %6.2fx\n", r.size.width,
                r.size.height, r.ref_segment, r.ref_network, ref, r.ref_accuracy, r.ours_segment, r.ours_network,
                ours, r.ours_accuracy, ref / ours);
  }
  std::printf("\nthe reference's segmentation by stage [ms per frame]\n");
  std::printf("%-10s | %8s %8s %8s %8s %8s\n", "resolution", "BGR>HSV", "inRange", "clean", "contour", "input");
  for (const Row& r : rows) {
    const afeis::segment::ReferenceStages& st = r.ref_stages;
    std::printf("%4dx%-5d | %8.3f %8.3f %8.3f %8.3f %8.3f\n", r.size.width, r.size.height, st.hsv_ms, st.range_ms,
                st.clean_ms, st.region_ms, st.input_ms);
  }

  // The plot: time per frame (bars) and accuracy (line) against resolution.
  const int W = 720, H = 400, pad = 60, n = static_cast<int>(rows.size());
  cv::Mat3b img(H, W, cv::Vec3b(255, 255, 255));
  double tmax = 0;
  for (const Row& r : rows) tmax = std::max(tmax, r.ref_segment + r.ref_network);
  const int slot = (W - 2 * pad) / n;
  for (int i = 0; i < n; ++i) {
    const Row& r = rows[static_cast<std::size_t>(i)];
    const int x = pad + i * slot;
    auto bar = [&](int dx, double seg_ms, double net_ms, cv::Scalar c1, cv::Scalar c2) {
      const int hs = static_cast<int>(seg_ms / tmax * (H - 2 * pad)), hn = static_cast<int>(net_ms / tmax * (H - 2 * pad));
      cv::rectangle(img, cv::Rect(x + dx, H - pad - hs, slot / 3, hs), c1, cv::FILLED);
      cv::rectangle(img, cv::Rect(x + dx, H - pad - hs - hn, slot / 3, hn), c2, cv::FILLED);
    };
    bar(slot / 8, r.ref_segment, r.ref_network, cv::Scalar(160, 160, 160), cv::Scalar(90, 90, 90));
    bar(slot / 8 + slot / 3 + 4, r.ours_segment, r.ours_network, cv::Scalar(40, 140, 250), cv::Scalar(20, 80, 200));
    char label[64];
    std::snprintf(label, sizeof label, "%dx%d  acc %.3f / %.3f", r.size.width, r.size.height, r.ref_accuracy,
                  r.ours_accuracy);
    cv::putText(img, label, {x, H - pad + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  char title[128];
  std::snprintf(title, sizeof title, "ms per frame (grey: reference, orange: ours; dark: network), max %.2f ms", tmax);
  cv::putText(img, title, {pad, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(png, img)) {
    std::fprintf(stderr, "frame_path_bench: cannot write %s\n", png.c_str());
    return 1;
  }
  std::printf("plot: %s\n", png.c_str());
  return 0;
}
