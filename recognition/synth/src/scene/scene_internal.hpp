// Internals of the scene renderer shared by textures.cpp and render.cpp: the
// precomputed textures and the per-thread scratch buffers. Not installed.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/synth/scene.hpp"

namespace afeis::synth {

// A distance past which nothing is seen: only veiling light [m].
inline constexpr float kFar = 1.0e4f;

// One background: scene radiance before the water (BGR, 8 bit) and, per
// texture row, the distance of what that row shows [m] (kFar: open water).
// Larger than the frame by the slack, so that each image crops it at its
// own offset.
struct BackgroundTexture {
  cv::Mat3b radiance;
  std::vector<float> distance;
};

struct SceneRenderer::Textures {
  int slack_x = 0, slack_y = 0;  // texture size minus frame size [px]
  std::array<std::vector<BackgroundTexture>, kBackgroundKinds> backgrounds;
  // Caustic light, tileable with period kCausticPeriod, stored 3-channel (the
  // same value in B, G, R) and padded by one period so a crop at any offset
  // below the period needs no wrapping: (H + P) x (W + P).
  cv::Mat3b caustics;
  // Sensor noise: normal deviates times kNoiseScale, 3 channels, padded by
  // kNoisePad so each frame crops it at its own offset.
  cv::Mat_<cv::Vec3s> noise;
  // Glove knit: a 64 x 64 tile of gains around 128 (repeats with & 63).
  cv::Mat1b fabric;
};

inline constexpr int kCausticPeriod = 256;
inline constexpr int kNoisePad = 64;
inline constexpr int kNoiseScale = 64;  // noise texture units per standard deviation

// Builds all textures for `config` (deterministic from config.texture_seed).
void build_textures(const SynthConfig& config, SceneRenderer::Textures* out);

struct FrameScratch::Work {
  cv::Mat3b roi;                  // motion blur source copy
  cv::Mat_<cv::Vec3w> accumulate; // motion blur sums
  std::vector<std::uint8_t> jpeg;
  cv::Mat3b decoded;
  std::vector<std::int32_t> row_a, row_k, row_v;  // per-row constants of the water pass (x 48)
};

}  // namespace afeis::synth
