// afeis record, replay, record info and dryrun --mcap as a user runs them,
// without joining a domain: bad flags and files are usage errors naming
// them (exit 2); dryrun --mcap reads the frames of a file written here.
#include <gtest/gtest.h>

#include "afeis/recording/mcap.hpp"
#include "run_afeis.hpp"
#include "temp_dir.hpp"
#include "topic_io.hpp"

namespace afeis::services {
namespace {

using testing::run_afeis;

bool has(const testing::Outcome& r, const std::string& text) { return r.out.find(text) != std::string::npos; }

TEST(RecordCliTest, BadFlagsAreUsageErrorsNamingTheFlag) {
  testing::TempDir dir("record-cli");
  auto r = run_afeis("record");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "afeis record: missing --out FILE")) << r.out;
  r = run_afeis("record --out " + dir.file("no/such/dive.mcap"));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "the folder " + dir.file("no/such") + " does not exist")) << r.out;
  r = run_afeis("record --out " + dir.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, ": is a directory")) << r.out;
  r = run_afeis("record --out " + dir.file("d.mcap") + " --topics gesture/frames,gesture/frame");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "--topics: unknown topic 'gesture/frame' (the topics: gesture/frames, gesture/vocabulary,"))
      << r.out;
  r = run_afeis("record --out " + dir.file("d.mcap") + " --compression gzip");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "--compression must be zstd, lz4 or none, got 'gzip'")) << r.out;
  const std::string junk = dir.write("junk.mcap", "not at all");
  r = run_afeis("replay " + junk + " --topics gesture/frames --from gesture/frames");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "give --topics or --from, not both")) << r.out;
  r = run_afeis("replay " + junk);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, junk + ": not an MCAP file")) << r.out;
  r = run_afeis("dryrun --keymaps keymaps/paper --mcap " + junk + " --signals A");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "give one of --signals, --frames and --mcap")) << r.out;
}

// A recording of one camera signing A (slot 0 of keymaps/paper: BEGIN) and
// the hand down, as afeis record writes it; `with_frames` false: the
// vocabulary alone.
void write_recording(const std::string& path, bool with_frames) {
  auto sink = recording::open_file_sink(path);
  ASSERT_TRUE(sink.ok());
  auto w = recording::McapWriter::open(std::move(*sink), {});
  ASSERT_TRUE(w.ok());
  auto schema = (*w)->add_schema("afeis::msg::GestureVocabulary", "omgidl", "");
  auto vocabulary = (*w)->add_channel(*schema, "gesture/vocabulary", "cdr", {});
  auto frame_schema = (*w)->add_schema("afeis::msg::GestureFrame", "omgidl", "");
  auto frames = (*w)->add_channel(*frame_schema, "gesture/frames", "cdr", {});
  msg::GestureVocabulary v;
  v.source_id("camera-1");
  v.classes({"A", "B"});
  recording::Message m;
  m.channel_id = *vocabulary;
  m.log_time = m.publish_time = 1765000000000000000;
  m.data = *encode_cdr<msg::GestureVocabularyPubSubType>(v);
  ASSERT_TRUE((*w)->write(m).ok());
  for (int i = 0; with_frames && i < 60; ++i) {
    msg::GestureFrame f;
    f.source_id("camera-1");
    f.seq(static_cast<std::uint64_t>(i + 1));
    f.stamp_ns(1765000000000000000 + i * 33000000ll);
    f.class_index(static_cast<std::int16_t>(i < 30 ? 0 : -1));
    f.confidence(i < 30 ? 0.95f : 0.0f);
    m.channel_id = *frames;
    m.sequence = static_cast<std::uint32_t>(i + 1);
    m.log_time = m.publish_time = static_cast<std::uint64_t>(f.stamp_ns());
    m.data = *encode_cdr<msg::GestureFramePubSubType>(f);
    ASSERT_TRUE((*w)->write(m).ok());
  }
  ASSERT_TRUE((*w)->close().ok());
}

TEST(RecordCliTest, DryrunMcapNamesTheCamerasThere) {
  testing::TempDir dir("record-cli");
  const std::string file = dir.file("dive.mcap");
  write_recording(file, true);
  auto r = run_afeis("dryrun --keymaps keymaps/paper --mcap " + file);
  EXPECT_EQ(r.code, 1) << r.out;  // mid-statement: BEGIN and nothing after it
  EXPECT_TRUE(has(r, R"({"kind":"signal","index":0,"gesture":"A","t_ms":1765000000)")) << r.out;
  EXPECT_TRUE(has(r, "the input ended in the middle of a statement: A")) << r.out;
  r = run_afeis("dryrun --keymaps keymaps/paper --mcap " + file + " --source cam-2");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, file + ": no frames of camera 'cam-2' (the cameras: camera-1)")) << r.out;
  r = run_afeis("dryrun --keymaps keymaps/paper --source camera-1 --signals A");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, "--source: only with --mcap")) << r.out;
  const std::string empty = dir.file("empty.mcap");
  write_recording(empty, false);
  r = run_afeis("dryrun --keymaps keymaps/paper --mcap " + empty);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r, empty + ": no gesture/frames in the recording")) << r.out;
  r = run_afeis("record info " + file);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r, file + ": 61 messages in 1 chunks, 1.9 s from 2025-12-06 05:46:40.000 UTC")) << r.out;
  EXPECT_TRUE(has(r, "  gesture/frames        afeis::msg::GestureFrame          60\n")) << r.out;
  EXPECT_TRUE(has(r, "programs sent: 0\n")) << r.out;
}

}  // namespace
}  // namespace afeis::services
