// The underwater camera around the synthetic hand: backgrounds, the glove's
// colour and shading, the water, and the camera's own faults. Every nuisance
// has a range in SynthConfig; FrameParams holds one image's draw, enough to
// render it again; SceneRenderer turns FrameParams into a BGR frame.
//
// Units: angles [deg], distances [m], image positions in shares of the frame,
// pixel values in 8-bit digital numbers [DN, 0-255].
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"

namespace afeis::synth {

// A closed interval [lo, hi] a nuisance is drawn from (uniformly unless its
// comment says otherwise). lo == hi fixes the value.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

// A colour as hue [deg, 0-360), saturation [0-1], value [0-1].
struct Hsv {
  double h = 0.0, s = 0.0, v = 0.0;
};
inline constexpr Hsv kOrangeGlove{24.0, 0.92, 0.95};  // the default
inline constexpr Hsv kGreenGlove{125.0, 0.85, 0.80};

// What lies behind the diver's hand.
enum class BackgroundKind { kOpenWater = 0, kPool = 1, kSand = 2, kRock = 3 };
inline constexpr int kBackgroundKinds = 4;
// "open_water", "pool", "sand", "rock".
const char* background_name(BackgroundKind kind);

struct SynthConfig {
  // Frame size [px]; the camera is Camera{} (60 deg horizontal) scaled to it.
  int width = 640;
  int height = 480;
  // Another lens: the horizontal field of view [deg] (square pixels, centred);
  // 0 keeps Camera{}'s.
  double horizontal_fov_deg = 0.0;
  Camera camera() const;
  // Seeds the precomputed background textures (not the per-image draws).
  std::uint64_t texture_seed = 0x5EEDull;
  int background_variants = 3;  // textures per background kind

  // --- hand pose ---
  Range in_plane_deg{-25.0, 25.0};      // added to the gesture's yaw
  Range out_of_plane_deg{-20.0, 20.0};  // added to roll and to pitch, each
  // Glove height in canonical view as a share of the frame height; sets the
  // distance. Drawn log-uniformly (distances spread evenly in scale).
  Range hand_share{0.2, 0.7};
  // Hand centre in the room left free by its size: -1 the left/top edge,
  // +1 the right/bottom edge (a value past ±1 puts the hand partly outside).
  Range position{-0.9, 0.9};
  double joint_jitter_deg = 4.0;  // deviation of every joint angle [deg], normal
  Range hand_scale{0.9, 1.1};     // one diver's hand against adult_hand(), all lengths
  Range finger_scale{0.94, 1.06}; // finger lengths on top of hand_scale
  Range girth_scale{0.92, 1.1};   // widths and radii (glove thickness) on top of hand_scale

  // --- glove ---
  Hsv glove = kOrangeGlove;        // base colour of the fabric
  double glove_hue_jitter_deg = 3.0;  // ± per image (dye lots, wear)
  Range glove_saturation{0.85, 1.0};  // times glove.s
  Range glove_value{0.8, 1.05};       // times glove.v
  Range light_azimuth_deg{-50.0, 50.0};   // 0: light from the top of the image, + to the right
  Range light_elevation_deg{20.0, 60.0};  // tilt of the light towards the camera
  Range key_light{1.2, 1.6};        // light on the near hand (sun from above, the vehicle's
                                    // lamp) against the daylight on the background
  Range ambient{0.35, 0.55};        // light reaching shadowed sides, share of direct
  Range specular{0.05, 0.3};        // highlight strength, share of white
  Range fabric{0.04, 0.12};         // contrast of the knit texture

  // --- water ---
  // Beam attenuation c = absorption + scattering [1/m] per channel; light from
  // distance d keeps exp(-c d) and the rest is the water's own colour
  // (veiling light). Absorption [1/m] (B, G, R): red fades first.
  std::array<double, 3> absorption{0.03, 0.07, 0.32};
  Range absorption_scale{0.7, 1.4};
  Range turbidity{0.05, 0.3};           // scattering [1/m]
  Range water_hue_deg{170.0, 215.0};    // veiling light: green-cyan to blue
  Range water_saturation{0.5, 0.8};     // veiling light saturation
  Range water_value{0.45, 0.85};        // veiling light brightness
  Range brightness{0.75, 1.15};         // overall exposure gain
  Range illumination_gradient{0.1, 0.6};  // top-to-bottom fall of daylight
  double caustics_probability = 0.5;
  Range caustics{0.08, 0.35};           // caustic light, share of full scale
  Range particles{0.0, 160.0};          // backscatter: suspended specks per frame
  double bubbles_probability = 0.4;
  Range bubbles{1.0, 14.0};             // rising bubbles per frame
  Range noise_sigma{1.0, 6.0};          // sensor noise deviation [DN]
  double motion_blur_probability = 0.3;
  Range motion_blur_px{2.0, 9.0};       // blur length at 640 px width [px]
  double jpeg_probability = 0.35;       // a JPEG round trip (of the hand's region)
  Range jpeg_quality{30.0, 90.0};

  // --- backgrounds ---
  std::array<double, kBackgroundKinds> background_weights{1.0, 1.0, 1.0, 1.0};
  double suit_probability = 0.5;       // the diver's dark suit behind the hand
  double other_arm_probability = 0.35; // the diver's other (dark-gloved) arm
  double distractor_probability = 0.7;
  Range distractors{1.0, 3.0};         // objects of the glove's hue, but dull or dark
};

// One image's draw: everything needed to render it again, and one line of a
// labels file (csv_header() / csv_row()).
struct FrameParams {
  std::uint64_t index = 0;  // the item index it was drawn for
  // The hand shape: blend(gesture, gesture_to, blend), then `relax` of the
  // way to a loosely curled hand (the re-forming of a repeated gesture).
  int gesture = 0;
  int gesture_to = -1;  // -1: same as gesture
  double blend = 0.0;
  double relax = 0.0;
  double in_plane_deg = 0.0, roll_deg = 0.0, pitch_deg = 0.0;  // added to the gesture's wrist
  double share = 0.4;               // glove height / frame height (sets the distance)
  double pos_x = 0.0, pos_y = 0.0;  // see SynthConfig::position
  double hand_scale = 1.0, finger_scale = 1.0, girth_scale = 1.0;
  double jitter_deg = 0.0;          // joint jitter deviation; angles from scene_seed
  bool visible = true;              // false: no hand in the frame at all
  // Glove.
  double glove_h = 24.0, glove_s = 0.9, glove_v = 0.9;
  double light_azimuth_deg = 0.0, light_elevation_deg = 40.0;
  double key_light = 1.4, ambient = 0.45, specular = 0.15, fabric = 0.08;
  // Water.
  double absorption_scale = 1.0, turbidity = 0.15;
  double water_h = 195.0, water_s = 0.7, water_v = 0.65, brightness = 1.0, gradient = 0.3;
  double caustics = 0.0;  // 0: none
  int particles = 0, bubbles = 0;
  double curtain = 0.0;   // bubble curtain density in front of the hand, 0-1
  double noise_sigma = 2.0;
  double blur_px = 0.0, blur_angle_deg = 0.0;  // motion blur; 0: none
  int jpeg_quality = 0;                        // 0: no JPEG round trip
  // Background.
  BackgroundKind background = BackgroundKind::kOpenWater;
  int background_variant = 0;
  double background_x = 0.0, background_y = 0.0;  // crop offset, share of the slack
  bool suit = false, other_arm = false;
  int distractors = 0;
  // Time [s] (caustics and bubbles move with it) and the seeds of the details
  // (joint jitter, bubble and distractor placement; per-frame noise).
  double time_s = 0.0;
  std::uint64_t scene_seed = 0, noise_seed = 0;

  static std::string csv_header();  // comma-separated column names
  std::string csv_row() const;      // gesture names, not indices
};

// Draws an image of gesture `gesture` (an index into gesture_table()) from
// the stream (seed, index): reproducible from those alone.
FrameParams draw_frame_params(const SynthConfig& config, int gesture, std::uint64_t seed,
                              std::uint64_t index);

// The glove's HSV range for cv::inRange in OpenCV units (H 0-180, S and V
// 0-255): the calibration a colour-glove segmenter would use for `glove`.
// Hue is not wrapped (clamped at 0 and 180).
struct HsvRange {
  cv::Scalar lo, hi;
};
HsvRange glove_hsv_range(const Hsv& glove);

// Reused buffers of one rendering thread; keep one per thread so that a loop
// of frames does not allocate.
struct FrameScratch {
  FrameScratch();
  ~FrameScratch();
  FrameScratch(FrameScratch&&) noexcept;
  FrameScratch& operator=(FrameScratch&&) noexcept;
  // The last frame's rasterizer output (part == 1: glove, 2: sleeve), before
  // blur and compression: the ground truth of the glove's pixels.
  HandBuffers hand;
  struct Work;
  std::unique_ptr<Work> work;
};

// Renders frames for one SynthConfig. Construction precomputes the
// background, caustic, noise and fabric textures for the frame size (tens of
// ms); render() is then const and safe to call from many threads at once,
// each with its own FrameScratch.
class SceneRenderer {
 public:
  explicit SceneRenderer(const SynthConfig& config);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  const SynthConfig& config() const;
  // Renders `params` into `out` (CV_8UC3 BGR, config size; reallocated only
  // if its size differs). Fails naming the field if a gesture index or the
  // background variant is out of range.
  Status render(const FrameParams& params, FrameScratch* scratch, cv::Mat3b* out) const;

  // The hand of `params` as posed in the camera (shape with jitter, wrist,
  // position), and the geometry of its diver.
  HandPose hand_pose(const FrameParams& params, HandGeometry* geometry) const;

  struct Textures;

 private:
  SynthConfig config_;
  std::unique_ptr<Textures> textures_;
};

}  // namespace afeis::synth
