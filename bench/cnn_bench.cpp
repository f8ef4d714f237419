// Inference at batch 1: our Classifier against OpenCV's cv::dnn running the
// same weights (exported as Darknet), in one run. One thread each for the
// fair comparison (cv::setNumThreads(1)), ours with its run-time chosen
// kernels and with the portable ones (what a CPU without AVX2 runs); then two
// threads: cv::dnn with two threads inside one inference, ours with one
// Classifier per thread (two frames at once: ours does not split one ~20 µs
// inference across threads).
// Prints the ratio at the end. Weights: the model in $AFEIS_CNN_MODEL if set,
// else a seeded random network of the default architecture (speed does not
// depend on the values).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/export.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/cnn/shapes.hpp"

namespace {

using namespace afeis::cnn;

constexpr int kImages = 16;

struct Fixture {
  std::unique_ptr<Network> net;
  std::vector<std::vector<uint8_t>> images;  // 64 × 64, 0/1
  std::vector<cv::Mat> blobs;                // the same as (1, 1, 64, 64) float blobs
  std::string cfg;
  std::vector<uint8_t> weights;
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    if (const char* path = std::getenv("AFEIS_CNN_MODEL")) {
      auto m = load_model(path);
      if (!m.ok()) {
        std::fprintf(stderr, "%s\n", m.error().message.c_str());
        std::exit(2);
      }
      x.net = std::make_unique<Network>(m->network);
    } else {
      x.net = std::make_unique<Network>(Network::create(default_architecture(50)).value());
      x.net->init(1);
    }
    const Shape in = x.net->input_shape();
    for (int i = 0; i < kImages; ++i) {
      std::vector<uint8_t> img(static_cast<size_t>(in.h) * in.w);
      if (i % 2 == 0)
        draw_toy_shape(static_cast<ToyShape>(i % kToyShapeCount), 100 + i, in.w, in.h, img.data());
      else
        draw_non_gesture(200 + i, in.w, in.h, img.data());
      const int sizes[] = {1, 1, in.h, in.w};
      cv::Mat blob(4, sizes, CV_32F);
      for (size_t j = 0; j < img.size(); ++j) blob.ptr<float>()[j] = img[j] ? 1.0f : 0.0f;
      x.images.push_back(std::move(img));
      x.blobs.push_back(blob);
    }
    x.cfg = darknet_cfg(*x.net).value();
    x.weights = darknet_weights(*x.net).value();
    return x;
  }();
  return f;
}

void BM_Ours(benchmark::State& state) {
  Fixture& f = fixture();
  Classifier c(*f.net, state.range(0) != 0);  // one per thread; range 1: portable kernels
  const int w = f.net->input_shape().w;
  size_t i = 0;
  for (auto _ : state) {
    const float* p = c.classify(f.images[i++ % kImages].data(), w);
    benchmark::DoNotOptimize(p[0]);
  }
}

void BM_CvDnn(benchmark::State& state) {
  Fixture& f = fixture();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::dnn::Net net = cv::dnn::readNetFromDarknet(f.cfg.data(), f.cfg.size(),
                                                 reinterpret_cast<const char*>(f.weights.data()),
                                                 f.weights.size());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  net.setInput(f.blobs[0]);
  net.forward();  // first run builds the graph
  size_t i = 0;
  for (auto _ : state) {
    net.setInput(f.blobs[i++ % kImages]);
    cv::Mat out = net.forward();
    benchmark::DoNotOptimize(out.data);
  }
  cv::setNumThreads(-1);
}

BENCHMARK(BM_Ours)->Name("cnn/ours/threads:1")->Arg(0)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Ours)->Name("cnn/ours_portable_kernels/threads:1")->Arg(1)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_CvDnn)->Name("cnn/cv_dnn/threads:1")->Arg(1)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_Ours)->Name("cnn/ours/2_frames_on_2_threads")->Arg(0)->Threads(2)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_CvDnn)->Name("cnn/cv_dnn/threads:2")->Arg(2)->MinTime(1.0)->UseRealTime();

// Remembers each benchmark's time per inference so that main can print ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      // With Threads(2) and real time, the time is wall time over the
      // iterations of both threads: already per frame.
      if (r.run_type == Run::RT_Iteration) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  double get(const std::string& prefix) const {
    for (const auto& [name, v] : ns_)
      if (name.rfind(prefix, 0) == 0) return v;
    return 0.0;
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("%s", describe(fixture().net->architecture()).c_str());
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ours = reporter.get("cnn/ours/threads:1"), cv1 = reporter.get("cnn/cv_dnn/threads:1");
  const double ours2 = reporter.get("cnn/ours/2_frames"), cv2 = reporter.get("cnn/cv_dnn/threads:2");
  const double portable = reporter.get("cnn/ours_portable_kernels/threads:1");
  if (ours > 0 && cv1 > 0)
    std::printf("one thread: ours %.2f us, cv::dnn %.2f us per inference: cv::dnn / ours = %.2f\n",
                ours / 1e3, cv1 / 1e3, cv1 / ours);
  if (portable > 0 && cv1 > 0)
    std::printf("one thread, portable kernels (no AVX2): ours %.2f us: cv::dnn / ours = %.2f\n",
                portable / 1e3, cv1 / portable);
  if (ours2 > 0 && cv2 > 0)
    std::printf("two threads: ours %.2f us per frame (2 in flight), cv::dnn %.2f us: ratio %.2f\n",
                ours2 / 1e3, cv2 / 1e3, cv2 / ours2);
  benchmark::Shutdown();
  return 0;
}
