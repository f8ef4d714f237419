// The topics (docs/dds.md), each a descriptor that holds the topic's name and
// its IDL type together: `node.open_reader(topic::kPrograms)` can only give a
// reader of msg::Program. The name is also the name of the topic's QoS
// profiles in deploy/afeis-profiles.xml.
#pragma once

#include "afeis/msg/afeisPubSubTypes.h"
#include "ids.hpp"

namespace afeis::services {

// A topic: P is the generated PubSubType (msg::ProgramPubSubType), P::type the sample.
template <typename P>
struct Topic {
  using PubSub = P;
  using Sample = typename P::type;
  const char* name;
};

namespace topic {
inline constexpr Topic<msg::GestureFramePubSubType> kFrames{"gesture/frames"};
inline constexpr Topic<msg::GestureVocabularyPubSubType> kVocabulary{"gesture/vocabulary"};
inline constexpr Topic<msg::SignalPubSubType> kSignals{"afeis/signals"};
inline constexpr Topic<msg::InterpreterStatePubSubType> kState{"afeis/state"};
inline constexpr Topic<msg::ProgramPubSubType> kPrograms{"vehicle/programs"};
// A console's ABORT: a Program of kind PROGRAM_ABORT, nothing else (docs/security.md).
inline constexpr Topic<msg::ProgramPubSubType> kAbort{"vehicle/abort"};
inline constexpr Topic<msg::VehicleCapabilitiesPubSubType> kCapabilities{"vehicle/capabilities"};
inline constexpr Topic<msg::VehicleStatusPubSubType> kStatus{"vehicle/status"};
inline constexpr Topic<msg::ProgramAckPubSubType> kAcks{"vehicle/acks"};
inline constexpr Topic<msg::SnapshotRequestPubSubType> kSnapshots{"vehicle/snapshots"};
inline constexpr Topic<msg::CameraPreviewPubSubType> kPreview{"camera/preview"};
inline constexpr Topic<msg::KeymapSetPubSubType> kKeymaps{"afeis/keymaps"};
}  // namespace topic

}  // namespace afeis::services
