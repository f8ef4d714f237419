// The line journal's promises, kept on real files: what it reads back, what
// it cuts off, and what it does when the disk fails under it (through
// FaultyFileSystem). After every fault the file, reopened through the real
// file system, must hold exactly the lines that were acknowledged.
#include "afeis/common/journal.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "faulty_file_system.hpp"
#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::FaultyFileSystem;
using afeis::testing::TempDir;
using Lines = std::vector<std::string>;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string joined(const Lines& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

std::string why(int error) { return std::strerror(error); }

// The file holds exactly `lines`, byte for byte and as a journal opened on it
// through the real file system reads them.
void expect_on_disk(const std::string& path, const Lines& lines) {
  EXPECT_EQ(read_file(path), joined(lines));
  auto reopened = LineJournal::open(path);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(reopened->lines(), lines);
}

// A journal at dir/signals through `fs`, already holding "zero" from an
// earlier run, so that lines() has something to keep.
LineJournal open_with_zero(const TempDir& dir, FileSystem& fs) {
  const std::string p = dir.write("signals", "zero\n");
  auto j = LineJournal::open(p, fs);
  EXPECT_TRUE(j.ok()) << j.error().message;
  return std::move(j.value());
}

// --- ordinary behaviour -----------------------------------------------------

TEST(LineJournalTest, CreatesTheFileAndItsDirectories) {
  TempDir dir("journal");
  const std::string p = dir.file("state/interpreter/signals");
  auto j = LineJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_TRUE(std::filesystem::is_regular_file(p));
  EXPECT_EQ(read_file(p), "");
  EXPECT_TRUE(j->lines().empty());
  EXPECT_EQ(j->path(), p);
}

TEST(LineJournalTest, ReadsBackEveryLineAfterAReopen) {
  TempDir dir("journal");
  const std::string p = dir.file("signals");
  {
    auto j = LineJournal::open(p);
    ASSERT_TRUE(j.ok()) << j.error().message;
    ASSERT_TRUE(j->append("one").ok());
    ASSERT_TRUE(j->append("").ok()) << "an empty line is a line";
    ASSERT_TRUE(j->append("three and more").ok());
    EXPECT_TRUE(j->lines().empty()) << "lines() is what open() read, not what was appended since";
    EXPECT_EQ(read_file(p), "one\n\nthree and more\n") << "on disk as soon as append returns";
  }
  expect_on_disk(p, {"one", "", "three and more"});
}

TEST(LineJournalTest, ACutLastLineIsIgnoredAndCutOffByTheFirstAppend) {
  TempDir dir("journal");
  const std::string p = dir.write("signals", "one\ntwo\nthr");  // killed mid-write
  auto j = LineJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_EQ(j->lines(), (Lines{"one", "two"}));
  EXPECT_EQ(read_file(p), "one\ntwo\nthr") << "open() only reads";
  ASSERT_TRUE(j->append("four").ok());
  expect_on_disk(p, {"one", "two", "four"});
}

TEST(LineJournalTest, ACutOnlyLineLeavesAnEmptyJournal) {
  TempDir dir("journal");
  const std::string p = dir.write("signals", "unfinish");
  auto j = LineJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_TRUE(j->lines().empty());
  EXPECT_EQ(read_file(p), "unfinish");
  ASSERT_TRUE(j->append("one").ok());
  expect_on_disk(p, {"one"});
}

TEST(LineJournalTest, OpeningChangesNothingInTheFile) {
  // What the owner may yet refuse (a corrupt line, a bad number) must be
  // there, byte for byte, for the person who looks at it afterwards.
  TempDir dir("journal");
  const std::string content = std::string("one\n\ngarbage \x01\xff\r\nsignal 12");
  const std::string p = dir.write("signals", content);
  FaultyFileSystem fs;  // only to count what reaches the disk
  {
    auto j = LineJournal::open(p, fs);
    ASSERT_TRUE(j.ok()) << j.error().message;
    EXPECT_EQ(j->lines(), (Lines{"one", "", "garbage \x01\xff\r"}));
  }  // refused by its owner: closed without an append
  EXPECT_EQ(fs.writes(), 0);
  EXPECT_EQ(fs.truncates(), 0);
  EXPECT_EQ(fs.syncs(), 0);
  EXPECT_EQ(read_file(p), content);
}

TEST(LineJournalTest, ReportsTheUnfinishedLastLineItIgnores) {
  TempDir dir("journal");
  const std::string p = dir.write("signals", "one\ntwo\nsig\\\x01");
  auto j = LineJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->torn_line().has_value());
  EXPECT_EQ(j->torn_line()->line, 3u);
  EXPECT_EQ(j->torn_line()->bytes, 5u);
  EXPECT_EQ(j->torn_line()->shown, "sig\\\\\\x01") << "escaped, so that a log line stays one line";
  EXPECT_EQ(j->torn_line()->message,
            "journal " + p +
                ":3: ignoring an unfinished last line of 5 bytes 'sig\\\\\\x01' (a write cut off by a kill: it never "
                "happened); it is cut off before the next line is appended");
  ASSERT_TRUE(j->append("three").ok());
  EXPECT_EQ(j->torn_line()->line, 3u) << "what open() found, still";
}

TEST(LineJournalTest, ALongUnfinishedLineIsShownCut) {
  TempDir dir("journal");
  const std::string p = dir.write("signals", "one\n" + std::string(100000, 'x'));
  auto j = LineJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->torn_line().has_value());
  EXPECT_EQ(j->torn_line()->bytes, 100000u);
  EXPECT_EQ(j->torn_line()->shown, std::string(60, 'x') + "...");
}

TEST(LineJournalTest, AJournalEndingInACompleteLineReportsNoUnfinishedOne) {
  TempDir dir("journal");
  auto j = LineJournal::open(dir.write("signals", "one\n"));
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_FALSE(j->torn_line().has_value());
  auto empty = LineJournal::open(dir.file("new"));
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_FALSE(empty->torn_line().has_value());
}

TEST(LineJournalTest, ShownBytesEscapesWhatAMessageCannotHold) {
  EXPECT_EQ(shown_bytes("signal 10 A"), "signal 10 A");
  EXPECT_EQ(shown_bytes(std::string("a\0b\tc\n\x7f\x80\\", 9)), "a\\x00b\\x09c\\x0a\\x7f\\x80\\\\");
  EXPECT_EQ(shown_bytes("abcdef", 3), "abc...");
  EXPECT_EQ(shown_bytes("abc", 3), "abc");
}

TEST(LineJournalTest, ALineWithANewlineIsRefused) {
  TempDir dir("journal");
  FaultyFileSystem fs;  // only to count what reaches the disk
  LineJournal j = open_with_zero(dir, fs);
  EXPECT_EQ(j.append("two\nlines").message(), "journal " + j.path() + ": a line may not hold a newline");
  EXPECT_EQ(j.append("ends\n").message(), "journal " + j.path() + ": a line may not hold a newline");
  EXPECT_EQ(fs.writes(), 0);
  expect_on_disk(j.path(), {"zero"});
}

TEST(LineJournalTest, SaysWhenTheDirectoryCannotBeCreated) {
  TempDir dir("journal");
  const std::string file = dir.write("a_file", "");
  const std::string p = file + "/sub/signals";
  auto j = LineJournal::open(p);
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().message, "journal " + p + ": cannot create directory " + file + "/sub: " + why(ENOTDIR));
}

TEST(LineJournalTest, SaysWhenTheFileCannotBeOpened) {
  TempDir dir("journal");
  std::filesystem::create_directories(dir.file("a_directory"));
  const std::string p = dir.file("a_directory");
  auto j = LineJournal::open(p);
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().message, "journal " + p + ": cannot open: " + why(EISDIR));
}

TEST(LineJournalTest, ANewJournalMakesItsDirectoryEntryDurableOnce) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  const std::string p = dir.file("state/signals");
  ASSERT_TRUE(LineJournal::open(p, fs).ok());
  EXPECT_EQ(fs.synced_directories(), Lines{dir.file("state")});
  ASSERT_TRUE(LineJournal::open(p, fs).ok());
  EXPECT_EQ(fs.synced_directories().size(), 1u) << "an existing file's entry is durable already";
}

TEST(LineJournalTest, EachAppendIsOneWriteAndOneSyncBeforeItReturns) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  ASSERT_TRUE(j.append("one").ok());
  EXPECT_EQ(fs.writes(), 1) << "a line is one write, so a kill leaves at most one unfinished tail";
  EXPECT_EQ(fs.syncs(), 1);
  EXPECT_EQ(fs.truncates(), 0);
}

TEST(LineJournalTest, AMovedJournalKeepsItsFile) {
  TempDir dir("journal");
  auto j = LineJournal::open(dir.file("signals"));
  ASSERT_TRUE(j.ok()) << j.error().message;
  LineJournal moved = std::move(j.value());
  ASSERT_TRUE(moved.append("one").ok());
  const Status lost = j->append("lost");
  EXPECT_FALSE(lost.ok()) << "the moved-from journal has nothing open";
  EXPECT_NE(lost.message().find(": not open"), std::string::npos) << lost.message();

  auto other = LineJournal::open(dir.file("other"));
  ASSERT_TRUE(other.ok()) << other.error().message;
  *other = std::move(moved);  // closes "other", takes over "signals"
  ASSERT_TRUE(other->append("two").ok());
  expect_on_disk(dir.file("signals"), {"one", "two"});
  expect_on_disk(dir.file("other"), {});
}

// --- faults under the journal -------------------------------------------------

TEST(LineJournalTest, AFailedWriteIsTakenBack) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  ASSERT_TRUE(j.append("one").ok());
  fs.fail_write();
  EXPECT_EQ(j.append("two").message(), "journal " + j.path() + ": cannot write: " + why(EIO));
  EXPECT_EQ(j.lines(), Lines{"zero"});
  expect_on_disk(j.path(), {"zero", "one"});

  ASSERT_TRUE(j.append("three").ok()) << "the fault was one write";
  expect_on_disk(j.path(), {"zero", "one", "three"});
}

TEST(LineJournalTest, AFailedSyncIsTakenBack) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  fs.fail_sync();
  // The write itself succeeded: the whole line was in the file until the
  // journal took it back.
  EXPECT_EQ(j.append("one").message(), "journal " + j.path() + ": cannot sync: " + why(EIO));
  EXPECT_EQ(fs.truncates(), 1);
  EXPECT_EQ(j.lines(), Lines{"zero"});
  expect_on_disk(j.path(), {"zero"});

  ASSERT_TRUE(j.append("two").ok());
  expect_on_disk(j.path(), {"zero", "two"});
}

TEST(LineJournalTest, AFullDiskIsTakenBack) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  fs.fill_disk_after(6);
  ASSERT_TRUE(j.append("four").ok()) << "5 bytes fit";
  EXPECT_EQ(j.append("three").message(), "journal " + j.path() + ": cannot write: " + why(ENOSPC))
      << "1 byte of 6 fits";
  expect_on_disk(j.path(), {"zero", "four"});
  EXPECT_EQ(j.append("x").message(), "journal " + j.path() + ": cannot write: " + why(ENOSPC))
      << "still full";
  EXPECT_EQ(j.lines(), Lines{"zero"});
  expect_on_disk(j.path(), {"zero", "four"});

  fs.heal();  // space freed
  ASSERT_TRUE(j.append("five").ok());
  expect_on_disk(j.path(), {"zero", "four", "five"});
}

TEST(LineJournalTest, APartialWriteIsTakenBack) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  fs.write_partly(3);
  EXPECT_EQ(j.append("unfinished").message(), "journal " + j.path() + ": cannot write: " + why(EIO));
  EXPECT_EQ(fs.truncates(), 1);
  EXPECT_EQ(j.lines(), Lines{"zero"});
  expect_on_disk(j.path(), {"zero"});

  ASSERT_TRUE(j.append("one").ok());
  expect_on_disk(j.path(), {"zero", "one"});
}

TEST(LineJournalTest, WhenTheTakeBackFailsTooTheNextOpenIgnoresThePartialLine) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  std::string p;
  {
    LineJournal j = open_with_zero(dir, fs);
    p = j.path();
    fs.write_partly(3);
    fs.fail_truncate();
    EXPECT_EQ(j.append("unfinished").message(), "journal " + p + ": cannot write: " + why(EIO));
    EXPECT_EQ(read_file(p), "zero\nunf") << "the partial line is still there";
  }  // the process ends here
  auto reopened = LineJournal::open(p);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(reopened->lines(), Lines{"zero"});
  ASSERT_TRUE(reopened->torn_line().has_value());
  EXPECT_EQ(reopened->torn_line()->line, 2u);
  EXPECT_EQ(reopened->torn_line()->shown, "unf");
  ASSERT_TRUE(reopened->append("one").ok());
  EXPECT_EQ(read_file(p), "zero\none\n");
}

TEST(LineJournalTest, WhenTheTakeBackFailsTooTheNextAppendStillLandsOnALineOfItsOwn) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  fs.write_partly(3);
  fs.fail_truncate();
  EXPECT_FALSE(j.append("unfinished").ok());
  ASSERT_TRUE(j.append("one").ok());
  EXPECT_EQ(read_file(j.path()), "zero\none\n") << "not 'unfone': the partial line is cut off first";
  // And the journal still knows where its acknowledged lines end.
  fs.fail_sync();
  EXPECT_FALSE(j.append("two").ok());
  expect_on_disk(j.path(), {"zero", "one"});
}

TEST(LineJournalTest, WhileThePartialLineCannotBeCutOffNothingIsAppended) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  LineJournal j = open_with_zero(dir, fs);
  fs.write_partly(3);
  fs.fail_truncate();
  EXPECT_FALSE(j.append("unfinished").ok());
  fs.fail_truncate();
  EXPECT_EQ(j.append("one").message(),
            "journal " + j.path() + ": cannot cut off an unfinished line before appending: " + why(EIO));
  EXPECT_EQ(fs.writes(), 1) << "'one' was not written after the partial line";
  EXPECT_EQ(read_file(j.path()), "zero\nunf");

  ASSERT_TRUE(j.append("two").ok());
  expect_on_disk(j.path(), {"zero", "two"});
}

TEST(LineJournalTest, AnUnfinishedLastLineThatCannotBeCutOffFailsTheFirstAppendNotTheOpen) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  const std::string p = dir.write("signals", "one\ntw");
  fs.fail_truncate();
  auto j = LineJournal::open(p, fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_EQ(fs.truncates(), 0) << "open() only reads";
  EXPECT_EQ(j->append("two").message(),
            "journal " + p + ": cannot cut off an unfinished line before appending: " + why(EIO));
  EXPECT_EQ(fs.writes(), 0) << "'two' would have run on from 'tw'";
  EXPECT_EQ(read_file(p), "one\ntw");

  ASSERT_TRUE(j->append("three").ok()) << "the fault was one truncate";
  expect_on_disk(p, {"one", "three"});
}

TEST(LineJournalTest, AFailedWriteAfterCuttingTheUnfinishedLineLeavesOnlyCompleteLines) {
  TempDir dir("journal");
  FaultyFileSystem fs;
  const std::string p = dir.write("signals", "one\ntw");
  auto j = LineJournal::open(p, fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  fs.write_partly(2);
  EXPECT_EQ(j->append("two").message(), "journal " + p + ": cannot write: " + why(EIO));
  expect_on_disk(p, {"one"});
}

// --- where the services keep their journals ------------------------------------

// Sets an environment variable for one test, and puts back what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) ::setenv(name, value, 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(LineJournalTest, TheDefaultStateDirComesFromTheEnvironmentInOrder) {
  ScopedEnv state("AFEIS_STATE_DIR", "/srv/afeis");
  ScopedEnv xdg("XDG_STATE_HOME", "/home/diver/.state");
  ScopedEnv home("HOME", "/home/diver");
  EXPECT_EQ(default_state_dir(), "/srv/afeis");
  ::setenv("AFEIS_STATE_DIR", "", 1);
  EXPECT_EQ(default_state_dir(), "/home/diver/.state/afeis") << "empty counts as unset";
  ::unsetenv("XDG_STATE_HOME");
  EXPECT_EQ(default_state_dir(), "/home/diver/.local/state/afeis");
  ::unsetenv("HOME");
  EXPECT_EQ(default_state_dir(), "afeis-state");
}

}  // namespace
}  // namespace afeis
