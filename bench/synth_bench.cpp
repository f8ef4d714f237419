// Frames per second of the synthetic diver on one core: the hand rasterizer
// alone, the whole camera frame (hand, scene, water and camera effects), and
// a dataset image (frame plus PNG encoding). Goal: >= 200 whole frames/s at
// 640 x 480. Run: build/bench/synth_bench (items_per_second is frames/s).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "afeis/synth/scene.hpp"

namespace {

using namespace afeis::synth;

// One renderer per size (its textures take a while), built outside the timing.
const SceneRenderer& renderer(int w, int h) {
  static std::map<std::pair<int, int>, std::unique_ptr<SceneRenderer>> cache;
  auto& r = cache[{w, h}];
  if (!r) {
    SynthConfig c;
    c.width = w;
    c.height = h;
    r = std::make_unique<SceneRenderer>(c);
  }
  return *r;
}

// 256 draws of the default nuisances, every gesture.
std::vector<FrameParams> draws(const SceneRenderer& r) {
  std::vector<FrameParams> out;
  for (std::uint64_t i = 0; i < 256; ++i) out.push_back(draw_frame_params(r.config(), static_cast<int>(i % 50), 1, i));
  return out;
}

void BM_RenderHand(benchmark::State& state) {
  const SceneRenderer& r = renderer(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<FrameParams> ps = draws(r);
  std::vector<HandPose> poses;
  std::vector<HandGeometry> geometries(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) poses.push_back(r.hand_pose(ps[i], &geometries[i]));
  const Camera cam = r.config().camera();
  HandBuffers buffers;
  std::size_t i = 0;
  for (auto _ : state) {
    render_hand(geometries[i], poses[i], cam, &buffers);
    benchmark::DoNotOptimize(buffers.box);
    i = (i + 1) % poses.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_WholeFrame(benchmark::State& state) {
  const SceneRenderer& r = renderer(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<FrameParams> ps = draws(r);
  FrameScratch scratch;
  cv::Mat3b out;
  std::size_t i = 0;
  for (auto _ : state) {
    const afeis::Status s = r.render(ps[i], &scratch, &out);
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(out.data);
    i = (i + 1) % ps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// The frame without its (35 %-likely) JPEG round trip: what the rest costs.
void BM_WholeFrameNoJpeg(benchmark::State& state) {
  const SceneRenderer& r = renderer(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::vector<FrameParams> ps = draws(r);
  for (FrameParams& p : ps) p.jpeg_quality = 0;
  FrameScratch scratch;
  cv::Mat3b out;
  std::size_t i = 0;
  for (auto _ : state) {
    (void)r.render(ps[i], &scratch, &out);
    benchmark::DoNotOptimize(out.data);
    i = (i + 1) % ps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// A dataset image as `afeis synth dataset` makes it: frame plus PNG (level 1,
// run-length strategy) or JPEG (quality 95); arg 2: 0 PNG, 1 JPEG.
void BM_DatasetImage(benchmark::State& state) {
  const SceneRenderer& r = renderer(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<FrameParams> ps = draws(r);
  FrameScratch scratch;
  cv::Mat3b out;
  std::vector<uchar> png;
  std::size_t i = 0;
  for (auto _ : state) {
    (void)r.render(ps[i], &scratch, &out);
    if (state.range(2) == 0) {
      cv::imencode(".png", out, png, {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
    } else {
      cv::imencode(".jpg", out, png, {cv::IMWRITE_JPEG_QUALITY, 95});
    }
    benchmark::DoNotOptimize(png.data());
    i = (i + 1) % ps.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({320, 240})->Args({640, 480})->Args({1280, 720})->ArgNames({"w", "h"})->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_RenderHand)->Apply(sizes);
BENCHMARK(BM_WholeFrame)->Apply(sizes);
BENCHMARK(BM_WholeFrameNoJpeg)->Apply(sizes);
BENCHMARK(BM_DatasetImage)
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->ArgNames({"w", "h", "jpeg"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
