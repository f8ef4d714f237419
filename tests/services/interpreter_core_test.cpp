// The interpreter service's core without DDS: frames in, signals, programs
// and state out, on the test's own clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

#include "afeis/common/journal.hpp"
#include "afeis/vehicle/sim.hpp"
#include "convert.hpp"
#include "ids.hpp"
#include "interpreter_core.hpp"
#include "interpreter_settings.hpp"
#include "signal_journal.hpp"
#include "faulty_file_system.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

namespace ip = afeis::interpreter;
using testing::TempDir;

const std::vector<std::string> kWorkedExample = {"A", "1", "D", "A", "1", "D", "1", "1", "D", "2", "D",
                                                 "A", "0", "B", "A", "3", "A", "C", "1", "B"};

// Settings as `afeis interpreter` reads them from `args`.
InterpreterSettings settings(const std::vector<std::string>& args) {
  Flags flags = interpreter_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  auto s = read_interpreter_settings(flags);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return std::move(*s);
}

class InterpreterCoreTest : public ::testing::Test {
 protected:
  // A core on the paper's keymaps with its journal in a fresh directory.
  std::unique_ptr<InterpreterCore> make(std::vector<std::string> extra = {},
                                        const std::string& keymaps = "keymaps/paper") {
    std::vector<std::string> args = {"--keymaps", keymaps, "--vocabulary", "keymaps/vocabulary.txt",
                                     "--state-dir", dir_.path()};
    args.insert(args.end(), extra.begin(), extra.end());
    InterpreterSettings s = settings(args);
    auto journal = LineJournal::open(s.journal_path());
    EXPECT_TRUE(journal.ok()) << journal.error().message;
    auto core = std::make_unique<InterpreterCore>(std::move(s), std::move(*journal));
    EXPECT_TRUE(core->restore().ok());
    auto names = ip::read_vocabulary("keymaps/vocabulary.txt");
    EXPECT_TRUE(names.ok());
    names_ = *names;
    return core;
  }

  // A core whose journal is written through `disk`, with a camera and a vehicle.
  std::unique_ptr<InterpreterCore> make_connected_on(afeis::testing::FaultyFileSystem& disk) {
    names_ = *ip::read_vocabulary("keymaps/vocabulary.txt");
    InterpreterSettings s = settings({"--keymaps", "keymaps/paper", "--state-dir", dir_.path()});
    auto journal = LineJournal::open(s.journal_path(), disk);
    EXPECT_TRUE(journal.ok());
    auto core = std::make_unique<InterpreterCore>(std::move(s), std::move(*journal));
    EXPECT_TRUE(core->restore().ok());
    core->on_vocabulary("camera-1", names_, "test");
    connect(*core);
    return core;
  }

  void connect(InterpreterCore& core, const std::string& vehicle = "sim-1") {
    core.on_capabilities(vehicle, vehicle::make_sim()->capabilities(), "sim");
    core.on_status(vehicle);
  }

  int index_of(const std::string& gesture) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == gesture) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no gesture " << gesture;
    return -1;
  }

  // The diver holds `gesture` for 0.5 s in front of `camera`, then drops the
  // hand for 0.3 s; frames every 33 ms on the camera's clock and ours.
  void sign(InterpreterCore& core, const std::string& gesture, const std::string& camera = "camera-1") {
    for (int i = 0; i < 15; ++i) frame(core, camera, index_of(gesture));
    for (int i = 0; i < 9; ++i) frame(core, camera, -1);
  }
  void frame(InterpreterCore& core, const std::string& camera, int cls) {
    t_ += 33;
    core.on_frame({camera, t_, cls, cls >= 0 ? 0.99f : 0.0f}, t_);
    core.tick(t_);
  }

  TempDir dir_{"interpreter_core"};
  std::vector<std::string> names_;
  std::int64_t t_ = 1000;
};

TEST_F(InterpreterCoreTest, TheWorkedExampleBecomesOneProgramForAllVehicles) {
  auto core = make();
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  for (const auto& g : kWorkedExample) sign(*core, g);

  const auto signals = core->take_signals();
  ASSERT_EQ(signals.size(), kWorkedExample.size());
  for (std::size_t i = 0; i < signals.size(); ++i) {
    EXPECT_EQ(signals[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(signals[i].gesture, kWorkedExample[i]);
    EXPECT_EQ(signals[i].disposition, ip::Disposition::kAccepted) << i;
    EXPECT_EQ(signals[i].source, "camera-1");
  }
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_EQ(programs[0].vehicle_id, kAllVehicles);
  EXPECT_EQ(programs[0].program_id, "interpreter/1");
  EXPECT_FALSE(programs[0].abort);
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT");
  const StateOutput st = core->state();
  EXPECT_EQ(st.programs_sent, 1u);
  ASSERT_EQ(st.functions.size(), 1u);
  EXPECT_EQ(st.functions[0].slot, 1);
  EXPECT_TRUE(st.pending.empty());
  EXPECT_EQ(st.last_error, "");
}

// Read-back (docs/confirmation.md): the finished statement is shown and waits
// for CONFIRM (ok in the field set), across a restart too: the journal holds
// the signals, and the same options read them again.
TEST_F(InterpreterCoreTest, ReadBackRunsAStatementOnlyOnceTheDiverConfirmsIt) {
  const std::vector<std::string> task1 = {"A", "1", "A", "thumb_down", "1", "D", "l_shape", "B"};
  {
    auto core = make({"--read-back"}, "keymaps/field");
    core->on_vocabulary("camera-1", names_, "test");
    connect(*core);
    for (const auto& g : task1) sign(*core, g);
    EXPECT_TRUE(core->take_programs().empty());
    const StateOutput st = core->state();
    EXPECT_EQ(st.pending, task1);
    EXPECT_EQ(st.expected_kinds, (std::vector<std::string>{"CONFIRM"}));
    EXPECT_EQ(st.expected_gestures, (std::vector<std::string>{"ok"}));
    sign(*core, "thumb_up");  // a stray shape while it waits changes nothing
    EXPECT_TRUE(core->take_programs().empty());
    EXPECT_EQ(core->state().pending, task1);
  }
  auto core = make({"--read-back"}, "keymaps/field");  // restarted from the journal
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  EXPECT_TRUE(core->take_programs().empty());
  EXPECT_EQ(core->state().pending, task1);
  sign(*core, "ok");
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u) << core->state().last_error;
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT");
  EXPECT_TRUE(core->state().pending.empty());
  EXPECT_EQ(core->state().expected_kinds, (std::vector<std::string>{"BEGIN", "DEF", "SET"}));
}

TEST_F(InterpreterCoreTest, FramesBeforeTheVocabularyAreNotRead) {
  auto core = make();
  connect(*core);
  sign(*core, "A");
  EXPECT_TRUE(core->take_signals().empty());
  core->on_vocabulary("camera-1", names_, "test");
  sign(*core, "A");
  EXPECT_EQ(core->take_signals().size(), 1u);
}

TEST_F(InterpreterCoreTest, TheSameGestureFromASecondCameraIsOneSignal) {
  auto core = make();
  core->on_vocabulary("camera-1", names_, "test");
  core->on_vocabulary("camera-2", names_, "test");
  // Both cameras see the diver's A in the same frames.
  for (int i = 0; i < 15; ++i) {
    t_ += 33;
    core->on_frame({"camera-1", t_, index_of("A"), 0.99f}, t_);
    core->on_frame({"camera-2", t_, index_of("A"), 0.99f}, t_);
    core->tick(t_);
  }
  for (int i = 0; i < 9; ++i) {
    frame(*core, "camera-1", -1);
    frame(*core, "camera-2", -1);
  }
  const auto signals = core->take_signals();
  ASSERT_EQ(signals.size(), 1u);
  EXPECT_EQ(signals[0].gesture, "A");
}

TEST_F(InterpreterCoreTest, AProgramNoVehicleCanRunIsNotSentAndItsLastSignalIsRejected) {
  auto core = make();
  core->on_vocabulary("camera-1", names_, "test");
  for (const auto& g : kWorkedExample) sign(*core, g);  // no vehicle connected
  EXPECT_TRUE(core->take_programs().empty());
  const auto signals = core->take_signals();
  ASSERT_EQ(signals.size(), kWorkedExample.size());
  EXPECT_EQ(signals.back().disposition, ip::Disposition::kRejected);
  const StateOutput st = core->state();
  EXPECT_NE(st.last_error.find("no vehicle is connected"), std::string::npos) << st.last_error;
  EXPECT_EQ(st.last_error_index, static_cast<std::int64_t>(kWorkedExample.size()) - 1);
}

TEST_F(InterpreterCoreTest, ProgramsAreCheckedAgainstTheNewestCapabilitiesOfTheVehicle) {
  auto core = make();
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  // The vehicle publishes its capabilities again, without SNAPSHOT now.
  vehicle::Capabilities fewer = vehicle::make_sim()->capabilities();
  fewer.commands.erase(std::remove_if(fewer.commands.begin(), fewer.commands.end(),
                                      [](const vehicle::CommandSpec& c) { return c.name == "SNAPSHOT"; }),
                       fewer.commands.end());
  core->on_capabilities("sim-1", fewer, "sim");
  for (const auto& g : kWorkedExample) sign(*core, g);
  EXPECT_TRUE(core->take_programs().empty());
  EXPECT_NE(core->state().last_error.find("the vehicle has no command SNAPSHOT"), std::string::npos)
      << core->state().last_error;
  // And again, with SNAPSHOT back: the next program goes.
  core->on_capabilities("sim-1", vehicle::make_sim()->capabilities(), "sim");
  for (const auto& g : {"A", "1", "A", "C", "1", "B"}) sign(*core, g);  // BEGIN 1 DO CALL 1 END
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u) << core->state().last_error;
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT");
}

TEST_F(InterpreterCoreTest, AVehicleThatLostItsLivelinessGetsNothing) {
  auto core = make();
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  core->on_vehicle_lost("sim-1");
  for (const auto& g : kWorkedExample) sign(*core, g);
  EXPECT_TRUE(core->take_programs().empty());
  EXPECT_NE(core->state().last_error.find("no vehicle is connected"), std::string::npos);
}

TEST_F(InterpreterCoreTest, ARestartRestoresFunctionsAndNeverReusesAProgramId) {
  {
    auto core = make();
    core->on_vocabulary("camera-1", names_, "test");
    connect(*core);
    for (const auto& g : kWorkedExample) sign(*core, g);
    ASSERT_EQ(core->take_programs().size(), 1u);
  }
  auto core = make();  // the same journal
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  StateOutput st = core->state();
  EXPECT_EQ(st.programs_sent, 1u);
  ASSERT_EQ(st.functions.size(), 1u);
  const auto again = core->take_programs();  // the last one, sent again (a vehicle that has it ignores it)
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].program_id, "interpreter/1");
  for (const auto& g : {"A", "1", "A", "C", "1", "B"}) sign(*core, g);  // BEGIN 1 DO CALL 1 END
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_EQ(programs[0].program_id, "interpreter/2");
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT");
  EXPECT_EQ(core->take_signals().front().index, static_cast<std::int64_t>(kWorkedExample.size()));
}

// Restores a core from a journal holding `content`; what it logged (its
// path cut off the front of each line). `programs_sent` gets the count of
// programs it restored, `again` the programs it sends again.
std::string restore_from(const std::string& content, std::uint64_t* programs_sent = nullptr,
                         std::vector<ProgramOutput>* again = nullptr) {
  TempDir dir("interpreter_core_restore");
  InterpreterSettings s = settings({"--keymaps", "keymaps/paper", "--state-dir", dir.path()});
  dir.write("interpreter.signals", content);
  auto journal = LineJournal::open(s.journal_path());
  if (!journal.ok()) return journal.error().message;
  InterpreterCore core(std::move(s), std::move(*journal));
  ::testing::internal::CaptureStderr();
  const Status st = core.restore();
  std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(st.ok()) << st.message();
  if (programs_sent != nullptr) *programs_sent = core.state().programs_sent;
  if (again != nullptr) *again = core.take_programs();
  for (std::size_t at = log.find(dir.path() + "/"); at != std::string::npos; at = log.find(dir.path() + "/")) {
    log.erase(at, dir.path().size() + 1);
  }
  return log;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(InterpreterCoreTest, ACorruptJournalLineIsSkippedNamedByFileAndLineAndTheRestIsKept) {
  // DEF 1 (DOWN 1; SNAPSHOT) END, with a corrupt line in the middle of nothing
  // that matters, then line 3 of garbage: the function is restored.
  std::string journal;
  std::int64_t t = 1000;
  const std::vector<std::string> def = {"A", "1", "D", "A", "1", "D", "1", "1", "D", "2", "D", "A", "0", "B"};
  for (std::size_t i = 0; i < def.size(); ++i) {
    journal += "signal " + std::to_string(t += 500) + " " + def[i] + "\n";
    if (i == 2) journal += "program x\nsig\x01nal 7 A\n";
  }
  std::uint64_t sent = 0;
  const std::string log = restore_from(journal, &sent);
  EXPECT_TRUE(has(log, "interpreter.signals:4: bad line 'program x': the program sequence number 'x' is not a whole "
                       "number from 1 to 9007199254740991; skipped, the other lines are kept"))
      << log;
  EXPECT_TRUE(has(log, "interpreter.signals:5: bad line 'sig\\x01nal 7 A': unknown entry 'sig\\x01nal'")) << log;
  EXPECT_TRUE(has(log, "restored 14 signals")) << log;
  EXPECT_TRUE(has(log, "1 functions")) << log;
  // Either skipped line may have named a program: the next id is past both.
  EXPECT_EQ(sent, 2u);
  EXPECT_TRUE(has(log, "2 line(s) skipped; the next program id is interpreter/3")) << log;
}

TEST_F(InterpreterCoreTest, ANegativeProgramNumberInTheJournalIsSkippedNotWrapped) {
  std::uint64_t sent = 0;
  EXPECT_TRUE(has(restore_from("signal 1000 A\nprogram -5\n", &sent),
                  "interpreter.signals:2: bad line 'program -5': the program sequence number '-5' is not a whole "
                  "number from 1 to 9007199254740991; skipped"));
  EXPECT_EQ(sent, 1u) << "-5 read as unsigned would wrap the next ids onto ids already run";
}

TEST_F(InterpreterCoreTest, AProgramNumberWhoseIncrementWouldWrapIsSkipped) {
  EXPECT_TRUE(has(restore_from("program 18446744073709551615\n"),
                  "interpreter.signals:1: bad line 'program 18446744073709551615': the program sequence number "
                  "'18446744073709551615' is not a whole number from 1 to 9007199254740991; skipped"));
}

TEST_F(InterpreterCoreTest, TheLargestProgramNumberIsRestoredAndTheNextIdFollowsIt) {
  std::uint64_t sent = 0;
  restore_from("program 3\nprogram 9007199254740991\nprogram 7\n", &sent);
  EXPECT_EQ(sent, 9007199254740991u);
  restore_from("signal 1000 A program 9007199254740991\n", &sent);
  EXPECT_EQ(sent, 9007199254740991u);
}

TEST_F(InterpreterCoreTest, ANegativeSignalTimeInTheJournalIsSkipped) {
  EXPECT_TRUE(has(restore_from("signal -5 A\n"),
                  "interpreter.signals:1: bad line 'signal -5 A': the signal time '-5' is not a whole number of ms "
                  "from 0 to 253402300799999 (since the Unix epoch, up to the year 9999); skipped"));
}

TEST_F(InterpreterCoreTest, AJournalLineWithTrailingGarbageIsSkipped) {
  EXPECT_TRUE(has(restore_from("signal 1000 A\nprogram 3 x\n"),
                  "interpreter.signals:2: bad line 'program 3 x': trailing ' x' after the program sequence number"));
  EXPECT_TRUE(has(restore_from("signal 1000 A B\n"),
                  "interpreter.signals:1: bad line 'signal 1000 A B': trailing ' B' after the gesture"));
  EXPECT_TRUE(has(restore_from("signal 1000 A program 3 x\n"),
                  "interpreter.signals:1: bad line 'signal 1000 A program 3 x': trailing ' x' after the program "
                  "sequence number"));
}

TEST_F(InterpreterCoreTest, ASkippedLineIsLeftInTheFileAsItWas) {
  // The journal is only read at start: the person who looks at it later sees
  // what the service saw, the torn last line included (cut off only by the
  // next append).
  TempDir dir("interpreter_core_skipped");
  InterpreterSettings s = settings({"--keymaps", "keymaps/paper", "--state-dir", dir.path()});
  const std::string content = "signal 1000 A\nprogram -5\nsignal 2000 1\nsig";
  dir.write("interpreter.signals", content);
  {
    auto journal = LineJournal::open(s.journal_path());
    ASSERT_TRUE(journal.ok()) << journal.error().message;
    InterpreterCore core(std::move(s), std::move(*journal));
    ::testing::internal::CaptureStderr();
    EXPECT_TRUE(core.restore().ok());
    ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(core.state().pending, (std::vector<std::string>{"A", "1"}));
  }
  std::ifstream in(dir.file("interpreter.signals"), std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, content);
}

TEST_F(InterpreterCoreTest, AProgramJournalledButNeverPublishedIsSentAfterTheRestart) {
  // The kill comes between the END's journal line and the DDS write: the
  // core that journalled it is gone before its programs were taken.
  {
    auto core = make();
    core->on_vocabulary("camera-1", names_, "test");
    connect(*core);
    for (const auto& g : kWorkedExample) sign(*core, g);
  }
  const std::int64_t end_ms = t_;  // the END was confirmed while it was signed, its 24 frames before this
  ::testing::internal::CaptureStderr();
  auto core = make();
  const std::string log = ::testing::internal::GetCapturedStderr();
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_EQ(programs[0].program_id, "interpreter/1");
  EXPECT_EQ(programs[0].vehicle_id, kAllVehicles);
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT");
  // Stamped when it was signed, so a vehicle refuses it if that is too long ago.
  EXPECT_GE(programs[0].stamp_ms, end_ms - 24 * 33);
  EXPECT_LE(programs[0].stamp_ms, end_ms);
  EXPECT_TRUE(has(log, "sending program interpreter/1 again")) << log;
  // One line holds the END and its program's id: a kill leaves both or neither.
  std::ifstream in(dir_.file("interpreter.signals"));
  std::string line, last;
  while (std::getline(in, line)) last = line;
  EXPECT_NE(last.find(" B program 1"), std::string::npos) << last;
  EXPECT_TRUE(core->take_programs().empty()) << "sent again once";
}

TEST_F(InterpreterCoreTest, AnOldJournalsProgramLinesNameTheProgramSentAgain) {
  std::vector<ProgramOutput> again;
  std::string journal;
  std::int64_t t = 1000;
  for (const auto& g : kWorkedExample) journal += "signal " + std::to_string(t += 500) + " " + g + "\n";
  restore_from(journal + "program 4\n", nullptr, &again);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].program_id, "interpreter/4");
  EXPECT_EQ(describe(again[0].program), "DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT");
  restore_from(journal, nullptr, &again);
  EXPECT_TRUE(again.empty()) << "a program with no id was never sent";
}

TEST_F(InterpreterCoreTest, TheTargetVariablePicksOneVehicle) {
  TempDir dir("interpreter_core_targets");
  const std::string config =
      dir.write("i.yaml", "keymaps: keymaps/field\ntargets:\n  variable: 9\n  vehicles: [sim-1, sim-2]\n");
  auto core = make({"--config", config, "--keymaps", "keymaps/field"});
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core, "sim-1");
  connect(*core, "sim-2");
  for (const auto& g : {"A", "9", "E", "2", "B"}) sign(*core, g);  // SET 9 , 2 END
  EXPECT_EQ(core->state().target, "sim-2");
  for (const auto& g : {"A", "1", "A", "thumb_down", "1", "B"}) sign(*core, g);  // BEGIN 1 DO DOWN 1 END
  auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_EQ(programs[0].vehicle_id, "sim-2");
  EXPECT_EQ(describe(programs[0].program), "DOWN 1");

  for (const auto& g : {"A", "9", "E", "7", "B"}) sign(*core, g);  // no vehicle 7
  for (const auto& g : {"A", "1", "A", "thumb_down", "1", "B"}) sign(*core, g);
  EXPECT_TRUE(core->take_programs().empty());
  EXPECT_NE(core->state().last_error.find("target variable 9 is 7: no such vehicle (0 all, 1 sim-1, 2 sim-2)"),
            std::string::npos)
      << core->state().last_error;
}

TEST_F(InterpreterCoreTest, AnAbortGoesToEveryVehicle) {
  auto core = make({"--keymaps", "keymaps/field"});
  core->on_vocabulary("camera-1", names_, "test");
  connect(*core);
  sign(*core, "palm");  // ABORT in the field keymap
  const auto programs = core->take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_TRUE(programs[0].abort);
  EXPECT_EQ(programs[0].vehicle_id, kAllVehicles);
  EXPECT_EQ(core->take_signals().at(0).disposition, ip::Disposition::kAborted);
}

TEST_F(InterpreterCoreTest, AVehiclesRejectionOfOurProgramBecomesTheLastError) {
  auto core = make();
  core->on_ack({"sim-1", "other/3", AckKind::kRejected, "not ours"});
  EXPECT_EQ(core->state().last_error, "");
  core->on_ack({"sim-1", "interpreter/3", AckKind::kRejected, "stale"});
  EXPECT_EQ(core->state().last_error, "sim-1 rejected program interpreter/3: stale");
  EXPECT_EQ(core->state().last_error_index, -1);
}

TEST_F(InterpreterCoreTest, SamplesNamingAVehicleOrCameraBadlyAreIgnored) {
  auto core = make();
  core->on_vocabulary("../cam", names_, "test");  // its frames are never read
  core->on_capabilities("../../etc/evil", vehicle::make_sim()->capabilities(), "sim");
  core->on_status("../../etc/evil");
  core->on_vocabulary("camera-1", names_, "test");
  for (const auto& g : kWorkedExample) sign(*core, g);
  EXPECT_TRUE(core->take_programs().empty());  // the only "vehicle" was refused
  EXPECT_NE(core->state().last_error.find("no vehicle is connected"), std::string::npos) << core->state().last_error;
  for (int i = 0; i < 15; ++i) frame(*core, "../cam", index_of("A"));
  for (int i = 0; i < 9; ++i) frame(*core, "../cam", -1);
  EXPECT_EQ(core->take_signals().size(), kWorkedExample.size());  // none from ../cam
}

TEST_F(InterpreterCoreTest, ASignalThatCannotBeJournalledIsRefusedAndNothingEnteredIsLost) {
  afeis::testing::FaultyFileSystem disk;
  auto made = make_connected_on(disk);
  InterpreterCore& core = *made;
  // Every signal's line is written but the END's, the 20th write.
  disk.fail_write(static_cast<int>(kWorkedExample.size()), ENOSPC);
  for (const auto& g : kWorkedExample) sign(core, g);
  EXPECT_TRUE(core.take_programs().empty());
  const StateOutput st = core.state();
  EXPECT_NE(st.last_error.find("signal 19 (B) refused: journal " + dir_.file("interpreter.signals") +
                               ": cannot write: No space left on device"),
            std::string::npos)
      << st.last_error;
  EXPECT_EQ(st.last_error_index, 19);
  EXPECT_EQ(st.pending, (std::vector<std::string>{"A", "3", "A", "C", "1"})) << "as it was before the END";
  EXPECT_EQ(st.programs_sent, 0u);
  const auto signals = core.take_signals();
  ASSERT_EQ(signals.size(), kWorkedExample.size());
  EXPECT_EQ(signals.back().disposition, ip::Disposition::kRejected);
  // The diver signs END again: it goes in, with the index the refused one had.
  sign(core, "B");
  const auto programs = core.take_programs();
  ASSERT_EQ(programs.size(), 1u);
  EXPECT_EQ(describe(programs[0].program), "DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT");
  EXPECT_EQ(core.take_signals().back().index, 19);
}

TEST_F(InterpreterCoreTest, AFullDiskRefusesSignalsUntilSpaceReturnsAndLeavesNoHalfLine) {
  afeis::testing::FaultyFileSystem disk;
  auto made = make_connected_on(disk);
  InterpreterCore& core = *made;
  for (std::size_t i = 0; i < 14; ++i) sign(core, kWorkedExample[i]);  // DEF 1 ... END
  ASSERT_EQ(core.state().functions.size(), 1u);
  disk.fill_disk_after(5);  // part of the next line fits
  for (const auto& g : {"A", "3", "A"}) sign(core, g);
  auto refused = core.take_signals();
  ASSERT_EQ(refused.size(), 17u);
  for (std::size_t i = 14; i < 17; ++i) EXPECT_EQ(refused[i].disposition, ip::Disposition::kRejected) << i;
  EXPECT_TRUE(core.state().pending.empty());
  EXPECT_EQ(core.state().functions.size(), 1u) << "what it had is kept";
  disk.heal();
  for (std::size_t i = 14; i < kWorkedExample.size(); ++i) sign(core, kWorkedExample[i]);
  ASSERT_EQ(core.take_programs().size(), 1u);
  // On disk: whole lines only, each one a signal that went in.
  auto reopened = LineJournal::open(dir_.file("interpreter.signals"));
  ASSERT_TRUE(reopened.ok());
  EXPECT_FALSE(reopened->torn_line().has_value());
  EXPECT_EQ(reopened->lines().size(), kWorkedExample.size());
  for (const auto& line : reopened->lines()) EXPECT_TRUE(parse_signal_journal_line(line).ok()) << line;
}

TEST(KeymapTablesTest, EachSlotHasItsFileNameAndEveryGestureItNamesByName) {
  const InterpreterSettings s = settings({"--keymaps", "keymaps/paper", "--vocabulary", "keymaps/vocabulary.txt"});
  const std::vector<KeymapTableOutput> tables = keymap_tables(s.keymaps);
  ASSERT_EQ(tables.size(), 2u);
  EXPECT_EQ(tables[0].slot, 0);
  EXPECT_EQ(tables[0].name, "0.ini") << "without its folder";
  EXPECT_EQ(tables[1].slot, 1);
  const std::vector<std::pair<std::string, std::string>> left = {
      {"0", "FORWARD / digit 0"}, {"1", "LEFT / digit 1"}, {"2", "RIGHT / digit 2"}, {"3", "digit 3"},
      {"A", "BEGIN"},           {"B", "END"},            {"C", "CALL"},            {"D", "CMD_SEP"},
      {"E", "PARAM_SEP"}};
  EXPECT_EQ(tables[0].entries, left);
}

TEST(KeymapTablesTest, ASetBeyondTheIdlsBoundsIsCutNotRefused) {
  const std::string system = "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n";
  std::vector<std::pair<std::string, std::string>> files;
  std::string many = system + "[fn]\n";
  for (int i = 0; i < 300; ++i) many += "g" + std::to_string(1000 + i) + "=UP\n";
  many += std::string(70, 'x') + "=" + std::string(200, 'Y') + "\n";
  files.emplace_back("set/0.ini", many);
  for (int slot = 1; slot < 40; ++slot) files.emplace_back("set/" + std::to_string(slot) + "-more.ini", system);
  std::vector<ip::Diagnostic> problems;
  const ip::KeymapSet set = ip::build_keymap_set(files, nullptr, &problems);
  ASSERT_TRUE(problems.empty()) << problems.front().str();
  ASSERT_EQ(set.slots.size(), 40u);

  const std::vector<KeymapTableOutput> tables = keymap_tables(set);
  ASSERT_EQ(tables.size(), 32u);
  EXPECT_EQ(tables.back().slot, 31);
  EXPECT_EQ(tables.back().name, "31-more.ini");
  ASSERT_EQ(tables[0].entries.size(), 256u);
  EXPECT_EQ(tables[0].entries.front().first, "A") << "by gesture name";
  EXPECT_EQ(tables[0].entries.back().first, "g1250");
  for (const auto& t : tables) {
    for (const auto& [gesture, meaning] : t.entries) {
      EXPECT_LE(gesture.size(), 64u);
      EXPECT_LE(meaning.size(), 160u);
    }
  }

  // A meaning and a gesture longer than the IDL's strings, the UTF-8 kept whole.
  const std::string long_name = std::string(63, 'z') + "\xC3\xA9\xC3\xA9";  // 67 bytes: byte 64 is inside an "é"
  const ip::KeymapSet one = ip::build_keymap_set(
      {{"set/0.ini", system + "[fn]\nA1=" + std::string(200, 'Y') + "\n" + long_name + "=UP\n"}}, nullptr, &problems);
  ASSERT_TRUE(problems.empty()) << problems.front().str();
  const auto cut = keymap_tables(one);
  ASSERT_EQ(cut.size(), 1u);
  ASSERT_EQ(cut[0].entries.size(), 7u);
  EXPECT_EQ(cut[0].entries[0], (std::pair<std::string, std::string>{"A", "BEGIN"}));
  EXPECT_EQ(cut[0].entries[1].second, std::string(160, 'Y'));
  EXPECT_EQ(cut[0].entries[6].first, std::string(63, 'z')) << "cut before the character, not inside it";
}

TEST(InterpreterSettingsTest, AMissingKeymapAndABadConfigurationAreNamed) {
  TempDir dir("interpreter_settings");
  {
    Flags flags = interpreter_flags();
    ASSERT_EQ(flags.parse({}), Flags::Outcome::kRun);
    auto s = read_interpreter_settings(flags);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("no keymaps"), std::string::npos);
  }
  {
    const std::string config = dir.write("bad.yaml", "keymaps: keymaps/paper\nconfirmation:\n  mode: edgy\n");
    Flags flags = interpreter_flags();
    ASSERT_EQ(flags.parse({"--config", config}), Flags::Outcome::kRun);
    auto s = read_interpreter_settings(flags);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("bad.yaml:3: confirmation.mode: 'edgy' is not edge or window"),
              std::string::npos)
        << s.error().message;
  }
}

TEST(InterpreterSettingsTest, ReadBackNeedsACONFIRMGestureInEveryKeymap) {
  TempDir dir("interpreter_settings");
  EXPECT_FALSE(settings({"--keymaps", "keymaps/field"}).options.read_back);
  EXPECT_TRUE(settings({"--keymaps", "keymaps/field", "--read-back"}).options.read_back);
  const std::string on = dir.write("on.yaml", "keymaps: keymaps/field\nread_back: true\n");
  EXPECT_TRUE(settings({"--config", on}).options.read_back);
  // The paper's keymaps bind no CONFIRM: read back, nothing could ever run.
  const std::string paper = dir.write("paper.yaml", "keymaps: keymaps/paper\nread_back: true\n");
  Flags flags = interpreter_flags();
  ASSERT_EQ(flags.parse({"--config", paper}), Flags::Outcome::kRun);
  auto s = read_interpreter_settings(flags);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("paper.yaml:2: read_back: keymap 0 of keymaps/paper binds no CONFIRM gesture"),
            std::string::npos)
      << s.error().message;
}

TEST(InterpreterSettingsTest, NestingDepthComesFromTheLimitsSectionWithinItsRange) {
  TempDir dir("interpreter_settings");
  EXPECT_EQ(settings({"--keymaps", "keymaps/paper"}).options.limits.max_depth, 100);
  const std::string ok = dir.write("ok.yaml", "keymaps: keymaps/paper\nlimits:\n  max_depth: 7\n");
  EXPECT_EQ(settings({"--config", ok}).options.limits.max_depth, 7);
  const std::string bad = dir.write("bad.yaml", "keymaps: keymaps/paper\nlimits:\n  max_depth: 5000\n");
  Flags flags = interpreter_flags();
  ASSERT_EQ(flags.parse({"--config", bad}), Flags::Outcome::kRun);
  auto s = read_interpreter_settings(flags);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("bad.yaml:3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("max_depth"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace afeis::services
