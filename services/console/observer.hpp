// The console's DDS side: a reader on every topic feeding a ConsoleCore. The
// console prints what poll() returns; `afeis demo` and the integration tests
// read the same picture. Works whenever it starts: the durable topics
// (vocabulary, state, programs, capabilities) bring it up to date.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "console_core.hpp"
#include "node.hpp"

namespace afeis::services {

class Observer : public ConsoleCore {
 public:
  // Opens a reader on every topic of `node` (which must outlive it);
  // camera/preview (a few JPEGs a second per camera) only with `previews`.
  static Result<std::unique_ptr<Observer>> create(Node& node, bool previews = false);

  // Takes everything available; returns one line per news item, for a
  // person ("vehicle sim-1: EXECUTING interpreter/1 command 2 DOWN, depth 1.20 m").
  // A reader that fails is reported as a line ("error: reading ...").
  std::vector<std::string> poll();

 private:
  Observer() = default;

  Reader<msg::GestureFrame>* frames_in_ = nullptr;
  Reader<msg::GestureVocabulary>* vocabulary_in_ = nullptr;
  Reader<msg::Signal>* signals_in_ = nullptr;
  Reader<msg::InterpreterState>* state_in_ = nullptr;
  Reader<msg::Program>* programs_in_ = nullptr;
  Reader<msg::Program>* abort_in_ = nullptr;  // a console's ABORT
  Reader<msg::VehicleCapabilities>* capabilities_in_ = nullptr;
  Reader<msg::VehicleStatus>* status_in_ = nullptr;
  Reader<msg::ProgramAck>* acks_in_ = nullptr;
  Reader<msg::KeymapSet>* keymaps_in_ = nullptr;
  Reader<msg::CameraPreview>* preview_in_ = nullptr;  // null without previews
  std::map<eprosima::fastdds::dds::InstanceHandle_t, std::string> publication_vehicle_;
};

}  // namespace afeis::services
