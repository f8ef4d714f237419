// The recognition pipeline end to end, in one process: the synthetic diver
// signs the paper's worked example in front of a camera, the shipped model
// recognises each frame, the confirmation filter turns frames into signals,
// and the interpreter must produce exactly the paper's program.
#include <gtest/gtest.h>

#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/synth/source.hpp"

namespace afeis {
namespace {

const std::string kRoot = AFEIS_SOURCE_DIR;

TEST(PipelineTest, SyntheticDiverProgramsThePapersWorkedExample) {
  auto model = cnn::load_model(pipeline::default_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  pipeline::Recognizer recognizer(model.value(), segment::SegmentConfig{});
  camera::SourceOptions options;
  options.realtime = false;
  options.seed = 42;
  auto camera = synth::open_source("synthetic:" + kRoot + "/recognition/synth/scripts/paper_worked_example.script",
                                   options);
  ASSERT_TRUE(camera.ok()) << camera.error().message;
  auto keymaps = interpreter::load_keymap_set(kRoot + "/keymaps/paper");
  ASSERT_TRUE(keymaps.ok()) << keymaps.error().message;
  interpreter::Interpreter interp(std::move(keymaps.value()));
  auto filter = interpreter::make_confirmation_filter(interpreter::ConfirmationConfig{});
  ASSERT_TRUE(filter.ok());

  std::vector<std::string> signals, events;
  cv::Mat3b frame;
  std::int64_t t = 0;
  int frames = 0;
  for (;;) {
    auto r = (*camera)->read(&frame, &t);
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (*r == camera::ReadStatus::kEnd) break;
    ++frames;
    const pipeline::FrameResult f = recognizer.recognize(frame);
    interpreter::Recognition seen;
    seen.t_ms = t;
    if (f.class_index >= 0) seen.gesture = recognizer.class_names()[static_cast<std::size_t>(f.class_index)];
    seen.confidence = f.confidence;
    for (const auto& s : (*filter)->push(seen)) {
      signals.push_back(s.gesture);
      for (const auto& e : interp.feed(s.gesture, s.t_ms).events) events.push_back(interpreter::to_json(e));
    }
  }
  EXPECT_GT(frames, 500);
  const std::vector<std::string> expected_signals = interpreter::split_signals("A 1 D A 1 D 1 1 D 2 D A 0 B A 3 A C 1 B");
  EXPECT_EQ(signals, expected_signals);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0], R"({"kind":"define","function":1})");
  EXPECT_EQ(events[1],
            R"({"kind":"program","commands":[{"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},)"
            R"({"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},{"name":"DOWN","args":[1]},)"
            R"({"name":"SNAPSHOT","args":[]}]})");
}

}  // namespace
}  // namespace afeis
