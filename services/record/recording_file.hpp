// What afeis record writes and what record info, replay and dryrun --mcap
// read: the MCAP layout of docs/recording.md on top of afeis_recording
// (the schemas from the compiled-in IDL, a channel per topic, the "afeis"
// metadata), and the reading of a recorded dive's topics. No Fast DDS in
// this header: app/ (dryrun) includes it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/recording/mcap.hpp"

namespace afeis::services {

// idl/afeis.idl, as it was when the program was built.
extern const char* const kAfeisIdl;

// The topics of docs/dds.md, in pipeline order (recognizer's, interpreter's, vehicle's).
const std::vector<std::string>& recordable_topics();
// "a,b,c" → topics; the error names `flag` and the first unknown topic.
Result<std::vector<std::string>> parse_topic_list(const std::string& list, const std::string& flag);

// A recorded dive read through: its channels by id, and the report.
struct Recording {
  std::map<std::uint16_t, recording::Channel> channels;
  std::map<std::uint16_t, recording::Schema> schemas;
  recording::ReadReport report;
};
// Reads `path`, passing each message to `on_message` with its channel
// (return false to stop). Errors: read_mcap's, naming the file.
Result<Recording> read_recording(
    const std::string& path,
    const std::function<bool(const recording::Channel&, const recording::Message&)>& on_message);

// The gesture frames of one camera as `afeis dryrun --frames` reads them:
// each frame's stamp_ns in ms and its class named through the camera's
// recorded gesture/vocabulary, as the interpreter service reads them.
struct RecordedFrames {
  std::string source;   // the camera
  std::vector<interpreter::Recognition> frames;
  std::int64_t skipped = 0;  // frames before their camera's vocabulary (the interpreter drops them too)
  std::string problem;  // the file was cut: read_mcap's report
};
// `source` "": the first camera with a vocabulary. Errors: the file's, no
// gesture/frames in it, no such camera (naming the cameras there).
Result<RecordedFrames> read_recorded_frames(const std::string& path, const std::string& source);

}  // namespace afeis::services
