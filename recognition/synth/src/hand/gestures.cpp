// The 50 static gestures as data: one table, in the order of
// keymaps/vocabulary.txt (the recognizer's class index).
#include <array>

#include "afeis/synth/hand.hpp"

namespace afeis::synth {

namespace {

using Joints = std::array<double, 3>;  // MCP, PIP, DIP (thumb: CMC, MCP, IP) [deg]

// Finger postures.
constexpr Joints kStraight{0, 0, 0};
constexpr Joints kCurled{90, 100, 65};  // into the fist
constexpr Joints kCurved{45, 55, 35};   // the round of an O
constexpr Joints kOpenCurve{30, 45, 30};  // the round of a C
constexpr Joints kClawed{-10, 75, 55};  // bent at both finger joints
constexpr Joints kOverThumb{15, 90, 65};  // bent over onto the thumb (E)
constexpr Joints kKnuckle{90, 0, 0};    // bent at the knuckle only
constexpr Joints kHooked{0, 95, 65};    // a hook
constexpr Joints kRing{35, 70, 45};     // the index of a ring with the thumb
constexpr Joints kPinched{45, 45, 20};  // tips gathered at the thumb

// Thumb postures. The touching ones were solved for the thumb tip to meet
// the fingertips of adult_hand() (a throwaway least-squares fit).
struct Thumb {
  Joints flex;
  double spread, opposition;
};
constexpr Thumb kThumbTucked{{35, 35, 25}, 0, 55};   // over the curled fingers
constexpr Thumb kThumbPalm{{45, 40, 20}, -10, 75};   // folded across the palm
constexpr Thumb kThumbAlong{{0, 10, 0}, -28, 5};     // along the index's side
constexpr Thumb kThumbRight{{0, 0, 0}, 55, 0};       // out at a right angle
constexpr Thumb kThumbBeside{{0, 5, 5}, -5, 15};     // relaxed, beside the index
constexpr Thumb kThumbOut{{0, 0, 0}, 25, 10};        // opened away from the index
constexpr Thumb kThumbC{{10, 20, 15}, 10, 60};       // the lower arc of a C
constexpr Thumb kThumbO{{16, 17, 21}, 14, 68};       // meets index and middle (O)
constexpr Thumb kThumbOk{{11, 20, 23}, 10, 62};      // meets the index (ok)
constexpr Thumb kThumbD{{18, 16, 22}, 15, 71};       // meets the middle finger (D)
constexpr Thumb kThumbSeven{{17, 11, 18}, 16, 70};   // meets index and middle, pinched
constexpr Thumb kThumbE{{19, 23, 24}, 5, 65};        // under the bent fingertips
constexpr Thumb kThumbPinch{{13, 23, 23}, 6, 61};    // 15 mm short of the index tip
constexpr Thumb kThumbTulip{{26, 1, 4}, 10, 79};     // among the gathered tips
constexpr Thumb kThumbGun{{0, 0, 0}, 40, 0};         // the hammer of a pistol

struct Row {
  const char* name;
  Thumb thumb;
  Joints index, middle, ring, little;
  std::array<double, 4> spread;  // index, middle, ring, little
  WristPose wrist;               // roll, pitch, yaw
  const char* description;
};

HandShape shape_of(const Row& r) {
  HandShape s;
  s.flex = {r.thumb.flex, r.index, r.middle, r.ring, r.little};
  s.spread = {r.thumb.spread, r.spread[0], r.spread[1], r.spread[2], r.spread[3]};
  s.thumb_opposition = r.thumb.opposition;
  return s;
}

constexpr std::array<double, 4> kTogether{0, 0, 0, 0};
constexpr std::array<double, 4> kApart{12, 0, 12, 22};
constexpr std::array<double, 4> kWide{22, 0, 22, 30};
constexpr std::array<double, 4> kGathered{-10, 0, -10, -18};

// Wrist orientations {roll, pitch, yaw}.
constexpr WristPose kPalmUp{0, 0, 0};        // palm to the camera, fingers up
constexpr WristPose kBackUp{180, 0, 0};      // back of the hand to the camera
constexpr WristPose kThumbSide{-90, 0, 0};   // thumb side to the camera
constexpr WristPose kLittleSide{90, 0, 0};   // little-finger side to the camera

const Row kRows[] = {
    {"A", kThumbAlong, kCurled, kCurled, kCurled, kCurled, kTogether, kPalmUp,
     "fist, the thumb straight up along the index's side, palm to the camera"},
    {"B", kThumbPalm, kStraight, kStraight, kStraight, kStraight, kTogether, kPalmUp,
     "flat hand, fingers together and up, thumb folded across the palm, palm to the camera"},
    {"C", kThumbC, kOpenCurve, kOpenCurve, kOpenCurve, kOpenCurve, kTogether, kLittleSide,
     "fingers and thumb curved into a C, seen from the little-finger side"},
    {"D", kThumbD, kStraight, kCurved, kCurved, kCurved, kTogether, {-40, 0, 0},
     "index up, the other fingers curved round to meet the thumb, turned to show the thumb side"},
    {"E", kThumbE, kOverThumb, kOverThumb, kOverThumb, kOverThumb, kTogether, kLittleSide,
     "fingers bent over, their tips on the thumb folded across the palm, seen from the little-finger side"},
    {"0", kThumbO, kCurved, kCurved, kCurved, kCurved, kTogether, kThumbSide,
     "all fingers curved to meet the thumb in an O, seen through the O"},
    {"1", kThumbTucked, kStraight, kCurled, kCurled, kCurled, kTogether, kPalmUp,
     "index up, thumb over the curled fingers, palm to the camera"},
    {"2", kThumbTucked, kStraight, kStraight, kCurled, kCurled, {12, -12, 0, 0}, kPalmUp,
     "index and middle up in a V, palm to the camera"},
    {"3", kThumbOut, kStraight, kStraight, kCurled, kCurled, {8, -8, 0, 0}, kPalmUp,
     "thumb, index and middle out, palm to the camera"},
    {"4", kThumbPalm, kStraight, kStraight, kStraight, kStraight, kApart, kPalmUp,
     "four fingers up and apart, thumb across the palm, palm to the camera"},
    {"5", kThumbOut, kStraight, kStraight, kStraight, kStraight, kApart, kPalmUp,
     "all five apart, palm to the camera"},
    {"6", kThumbRight, kCurled, kCurled, kCurled, kStraight, {0, 0, 0, 25}, kPalmUp,
     "thumb and little finger out, the rest curled, palm to the camera (Chinese six)"},
    {"7", kThumbSeven, kPinched, kPinched, kCurled, kCurled, kTogether, {-60, 0, 0},
     "thumb, index and middle tips pinched together, the rest curled, turned to show the thumb side (Chinese seven)"},
    {"8", kThumbRight, kStraight, kCurled, kCurled, kCurled, kTogether, kPalmUp,
     "index up and thumb out sideways, the rest curled, palm to the camera (Chinese eight)"},
    {"9", kThumbTucked, kHooked, kCurled, kCurled, kCurled, kTogether, kLittleSide,
     "index bent into a hook over the fist, seen from the little-finger side (Chinese nine)"},
    {"fist", kThumbTucked, kCurled, kCurled, kCurled, kCurled, kTogether, {0, 75, 0},
     "all fingers curled, the knuckles (the flat of the fist) to the camera, palm down"},
    {"palm", kThumbBeside, kStraight, kStraight, kStraight, kStraight, kTogether, kPalmUp,
     "flat hand, fingers together and up, palm to the camera"},
    {"spread", kThumbOut, kStraight, kStraight, kStraight, kStraight, kWide, kBackUp,
     "open hand, fingers spread wide and up, back to the camera"},
    {"point_up", kThumbBeside, kStraight, kCurled, kCurled, kCurled, kTogether, kBackUp,
     "index up, the others curled, back of the hand to the camera"},
    {"point_down", kThumbBeside, kStraight, kCurled, kCurled, kCurled, kTogether, {180, 0, 180},
     "index pointing down, the others curled, back of the hand to the camera"},
    {"point_left", kThumbBeside, kStraight, kCurled, kCurled, kCurled, kTogether, {180, 0, -90},
     "index pointing left, the others curled, back of the hand to the camera"},
    {"point_right", kThumbBeside, kStraight, kCurled, kCurled, kCurled, kTogether, {180, 0, 90},
     "index pointing right, the others curled, back of the hand to the camera"},
    {"thumb_up", kThumbRight, kCurled, kCurled, kCurled, kCurled, kTogether, {180, 0, 90},
     "fist with the thumb out at a right angle and up, back of the hand to the camera"},
    {"thumb_down", kThumbRight, kCurled, kCurled, kCurled, kCurled, kTogether, {180, 0, -90},
     "fist with the thumb out at a right angle and down, back of the hand to the camera"},
    {"thumb_left", kThumbRight, kCurled, kCurled, kCurled, kCurled, kTogether, kBackUp,
     "fist with the thumb out at a right angle and left (hitchhiker), back of the hand to the camera"},
    {"thumb_right", kThumbRight, kCurled, kCurled, kCurled, kCurled, kTogether, {180, 0, 180},
     "fist with the thumb out at a right angle and right, back of the hand to the camera"},
    {"ok", kThumbOk, kRing, kStraight, kStraight, kStraight, kApart, {-75, 0, 0},
     "thumb and index tip in a ring, the other three up, seen through the ring"},
    {"rock", kThumbTucked, kStraight, kCurled, kCurled, kStraight, kTogether, kBackUp,
     "index and little finger up, thumb over the curled middle and ring, back to the camera"},
    {"shaka", kThumbRight, kCurled, kCurled, kCurled, kStraight, {0, 0, 0, 25}, {0, 0, -90},
     "thumb and little finger out, the rest curled, turned so the thumb is up"},
    {"pistol", kThumbGun, kStraight, kCurled, kCurled, kCurled, kTogether, {180, 0, 90},
     "thumb up, index pointing right, the rest curled, back to the camera"},
    {"claw", kThumbC, kClawed, kClawed, kClawed, kClawed, kWide, kPalmUp,
     "all fingers bent at both joints like a claw, palm to the camera"},
    {"pinch", kThumbPinch, {35, 50, 30}, kCurled, kCurled, kCurled, kTogether, {-90, 0, 90},
     "thumb and index tips a small gap apart, the rest curled, held sideways: fingers pointing right, seen from the thumb side"},
    {"vulcan", kThumbOut, kStraight, kStraight, kStraight, kStraight, {-3, 6, 14, 10}, kPalmUp,
     "fingers up in two pairs split between middle and ring finger, palm to the camera"},
    {"crossed", kThumbTucked, kStraight, kStraight, kCurled, kCurled, {-12, 16, 0, 0}, kBackUp,
     "middle finger crossed over the index, both up, the rest curled, back to the camera"},
    {"hook", kThumbTucked, kHooked, kCurled, kCurled, kCurled, kTogether, {90, 0, -90},
     "index bent into a hook (beckoning), palm up, seen from the side"},
    {"cup", kThumbC, {30, 30, 20}, {30, 30, 20}, {30, 30, 20}, {30, 30, 20}, kTogether, {90, 0, -90},
     "hand cupped like a bowl, palm up, seen from the side"},
    {"palm_down", kThumbBeside, kStraight, kStraight, kStraight, kStraight, kTogether, {0, 125, 0},
     "flat hand, palm down, fingers towards the camera and tipped down, seen from above its back"},
    {"palm_side", kThumbBeside, kStraight, kStraight, kStraight, kStraight, kTogether, {0, 0, 90},
     "flat hand, fingers together pointing right, palm to the camera"},
    {"l_shape", kThumbRight, kStraight, kCurled, kCurled, kCurled, kTogether, {0, 0, -90},
     "thumb up and index out to the left at a right angle, palm to the camera"},
    {"pinky_up", kThumbTucked, kCurled, kCurled, kCurled, kStraight, kTogether, kPalmUp,
     "little finger up, the rest curled, palm to the camera"},
    {"horns_down", kThumbTucked, kStraight, kCurled, kCurled, kStraight, kTogether, {180, 0, 180},
     "rock hand turned over, index and little finger pointing down"},
    {"fist_side", kThumbTucked, kCurled, kCurled, kCurled, kCurled, kTogether, {-90, 0, -90},
     "fist seen from the thumb side, knuckles pointing left"},
    {"two_side", kThumbTucked, kStraight, kStraight, kCurled, kCurled, kTogether, {180, 0, 90},
     "index and middle finger together, pointing right, back of the hand to the camera"},
    {"three_side", kThumbTucked, kStraight, kStraight, kStraight, kCurled, kTogether, {180, 0, -90},
     "index, middle and ring finger together, pointing left, back of the hand to the camera"},
    {"spread_side", kThumbOut, kStraight, kStraight, kStraight, kStraight, kWide, {0, 0, -90},
     "open hand, fingers spread, pointing left, palm to the camera"},
    {"ily", kThumbRight, kStraight, kCurled, kCurled, kStraight, {0, 0, 0, 15}, kBackUp,
     "thumb, index and little finger out, middle and ring curled, back to the camera"},
    {"pistol_down", kThumbGun, kStraight, kCurled, kCurled, kCurled, kTogether, {180, 0, 180},
     "pistol hand turned down, index pointing to the ground, back to the camera"},
    {"bent_palm", kThumbBeside, kKnuckle, kKnuckle, kKnuckle, kKnuckle, kTogether, kLittleSide,
     "fingers straight but bent 90 degrees at the knuckles, seen from the side"},
    {"spread_down", kThumbOut, kStraight, kStraight, kStraight, kStraight, kWide, {0, 0, 180},
     "open hand, fingers spread, pointing down, palm to the camera"},
    {"tulip", kThumbTulip, kPinched, kPinched, kPinched, kPinched, kGathered, {60, 0, 0},
     "all fingertips gathered at the thumb, pointing up, seen from the little-finger side"},
};

}  // namespace

const std::vector<GestureDef>& gesture_table() {
  static const std::vector<GestureDef> table = [] {
    std::vector<GestureDef> t;
    for (const Row& r : kRows) t.push_back(GestureDef{r.name, shape_of(r), r.wrist, r.description});
    return t;
  }();
  return table;
}

std::optional<int> gesture_index(std::string_view name) {
  const auto& t = gesture_table();
  for (int i = 0; i < static_cast<int>(t.size()); ++i)
    if (t[i].name == name) return i;
  return std::nullopt;
}

}  // namespace afeis::synth
