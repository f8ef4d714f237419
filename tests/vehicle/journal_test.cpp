// The program journal on real files in a fresh temporary directory: records
// survive a reopen, a torn last line counts as not written and is reported
// (and stays in the file until the next record), a corrupt line is skipped,
// named by file, line and field, and left in the file, and a record the disk failed
// to take (through FaultyFileSystem) is neither remembered nor left on disk.
#include "afeis/vehicle/journal.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "faulty_file_system.hpp"
#include "temp_dir.hpp"

namespace afeis::vehicle {
namespace {

namespace fs = std::filesystem;

class JournalTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name = "journal.txt") const { return dir_.file(name); }

  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void write(const std::string& p, const std::string& content) {
    std::ofstream(p, std::ios::binary) << content;
  }

  afeis::testing::TempDir dir_{"journal"};
};

TEST_F(JournalTest, CreatesTheFileAndItsDirectories) {
  const std::string p = path("vehicle/state/journal.txt");
  auto j = ProgramJournal::open(p);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_TRUE(fs::exists(p));
  EXPECT_EQ(read(p), "");
  EXPECT_FALSE(j->seen("diver/1"));
}

TEST_F(JournalTest, WritesOneLinePerRecordBeforeReturning) {
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->record_accepted("diver/1").ok());
  EXPECT_EQ(read(path()), "accepted diver/1\n") << "on disk as soon as the call returns";
  ASSERT_TRUE(j->record_accepted("diver/2").ok());
  ASSERT_TRUE(j->record_done("diver/1").ok());
  EXPECT_EQ(read(path()), "accepted diver/1\naccepted diver/2\ndone diver/1\n");
  EXPECT_TRUE(j->seen("diver/1"));
  EXPECT_TRUE(j->done("diver/1"));
  EXPECT_TRUE(j->seen("diver/2"));
  EXPECT_FALSE(j->done("diver/2"));
  EXPECT_EQ(j->unfinished(), std::vector<std::string>{"diver/2"});
}

TEST_F(JournalTest, ReopenedJournalRemembersEverything) {
  {
    auto j = ProgramJournal::open(path());
    ASSERT_TRUE(j.ok()) << j.error().message;
    ASSERT_TRUE(j->record_accepted("a/1").ok());
    ASSERT_TRUE(j->record_done("a/1").ok());
    ASSERT_TRUE(j->record_accepted("a/2").ok());
    ASSERT_TRUE(j->record_accepted("a/3").ok());
  }
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_TRUE(j->seen("a/1"));
  EXPECT_TRUE(j->done("a/1"));
  EXPECT_TRUE(j->seen("a/2"));
  EXPECT_FALSE(j->seen("a/4"));
  EXPECT_EQ(j->unfinished(), (std::vector<std::string>{"a/2", "a/3"}));
  ASSERT_TRUE(j->record_done("a/3").ok());
  ASSERT_TRUE(j->record_accepted("a/4").ok());

  auto again = ProgramJournal::open(path());
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->unfinished(), (std::vector<std::string>{"a/2", "a/4"}));
}

TEST_F(JournalTest, ATornLastLineCountsAsNotWrittenAndIsCutOffByTheNextRecord) {
  write(path(), "accepted a/1\ndone a/1\naccepted a/2\ndone a/");  // killed mid-write
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_TRUE(j->seen("a/2"));
  EXPECT_FALSE(j->done("a/2")) << "the torn record never returned success";
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\naccepted a/2\ndone a/") << "open() only reads";
  ASSERT_TRUE(j->record_accepted("a/3").ok());
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\naccepted a/2\naccepted a/3\n")
      << "the next record starts on a line of its own";
  auto again = ProgramJournal::open(path());
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->unfinished(), (std::vector<std::string>{"a/2", "a/3"}));
}

TEST_F(JournalTest, ATornOnlyLineLeavesAnEmptyJournal) {
  write(path(), "accepted a/");
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_FALSE(j->seen("a/"));
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  EXPECT_EQ(read(path()), "accepted a/1\n");
}

TEST_F(JournalTest, ReportsTheTornLastLineItIgnores) {
  write(path(), "accepted a/1\ndone a/");
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->torn_line().has_value());
  EXPECT_EQ(j->torn_line()->message,
            "journal " + path() +
                ":2: ignoring an unfinished last line of 7 bytes 'done a/' (a write cut off by a kill: it never "
                "happened); it is cut off before the next line is appended");

  write(path(), "accepted a/1\n");
  auto whole = ProgramJournal::open(path());
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  EXPECT_FALSE(whole->torn_line().has_value());
}

// What open() skipped in a journal holding `content`, one line each ("" when
// it failed to open at all, with the error after it).
std::string skipped_in(const std::string& p, const std::string& content) {
  std::ofstream(p, std::ios::binary) << content;
  auto j = ProgramJournal::open(p);
  if (!j.ok()) return "open failed: " + j.error().message;
  std::string out;
  for (const auto& s : j->skipped()) out += s + "\n";
  return out;
}

TEST_F(JournalTest, ASkippedLineIsLeftInTheFileAsItWas) {
  // A corrupt line, then a torn one: the journal opens, and not a byte of the
  // file changes, so the person who looks at it sees what the service saw.
  const std::string content = "accepted a/1\naccepted a/2 \x01\ndone a/";
  write(path(), content);
  afeis::testing::FaultyFileSystem fs;
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_EQ(j->skipped().size(), 1u);
  EXPECT_EQ(j->skipped()[0], path() + ":2: corrupt line 'accepted a/2 \\x01': trailing ' \\x01' after the program id");
  EXPECT_TRUE(j->torn_line().has_value());
  EXPECT_TRUE(j->seen("a/1"));
  EXPECT_FALSE(j->seen("a/2"));
  EXPECT_EQ(fs.writes() + fs.truncates() + fs.syncs(), 0);
  EXPECT_EQ(read(path()), content);
}

TEST_F(JournalTest, AProgramIdIsCheckedAsAWholeField) {
  EXPECT_EQ(skipped_in(path(), "accepted a/1 extra\n"),
            path() + ":1: corrupt line 'accepted a/1 extra': trailing ' extra' after the program id\n");
  EXPECT_EQ(skipped_in(path(), "done a/1 \n"), path() + ":1: corrupt line 'done a/1 ': trailing ' ' after the program id\n");
  EXPECT_EQ(skipped_in(path(), "accepted  a/1\n"),
            path() + ":1: corrupt line 'accepted  a/1', expected 'accepted ID' or 'done ID'\n");
  EXPECT_EQ(skipped_in(path(), "accepted a/1\r\n"),  // edited on another system
            path() + ":1: corrupt line 'accepted a/1\\x0d': the program id 'a/1\\x0d' is not 1 to 96 printable "
                     "characters\n");
  EXPECT_EQ(skipped_in(path(), "accepted " + std::string(97, 'x') + "\n"),
            path() + ":1: corrupt line 'accepted " + std::string(51, 'x') + "...': the program id '" +
                std::string(60, 'x') + "...' is not 1 to 96 printable characters\n");
  EXPECT_EQ(skipped_in(path(), "accepted " + std::string(96, 'x') + "\n"), "")
      << "96, the IDL's string<96>, is the longest";
}

TEST_F(JournalTest, ACorruptLineIsSkippedNamedByFileAndLineAndTheRestIsKept) {
  write(path(), "accepted a/1\nacepted a/2\naccepted a/3\ndone a/3\n");
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_EQ(j->skipped(),
            std::vector<std::string>{path() + ":2: corrupt line 'acepted a/2', expected 'accepted ID' or 'done ID'"});
  EXPECT_TRUE(j->seen("a/1"));
  EXPECT_TRUE(j->done("a/3"));
  EXPECT_EQ(j->unfinished(), std::vector<std::string>{"a/1"});

  EXPECT_EQ(skipped_in(path(), "accepted\n"),
            path() + ":1: corrupt line 'accepted', expected 'accepted ID' or 'done ID'\n");
  EXPECT_EQ(skipped_in(path(), "accepted a/1\n\n"),
            path() + ":2: corrupt line '', expected 'accepted ID' or 'done ID'\n");
  EXPECT_EQ(skipped_in(path(), "accepted a b\n"),
            path() + ":1: corrupt line 'accepted a b': trailing ' b' after the program id\n")
      << "an id has no spaces";
}

TEST_F(JournalTest, AnImpossibleOrderIsSkippedAndADoneWithoutItsAcceptedCountsAsRun) {
  write(path(), "accepted a/1\ndone a/2\n");
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->skipped(), std::vector<std::string>{path() + ":2: 'done a/2' before 'accepted a/2' (a lost line): "
                                                            "counted as accepted and done"});
  EXPECT_TRUE(j->seen("a/2")) << "it ran: never again";
  EXPECT_TRUE(j->done("a/2"));
  EXPECT_EQ(skipped_in(path(), "accepted a/1\naccepted a/1\n"), path() + ":2: program a/1 accepted twice\n");
  EXPECT_EQ(skipped_in(path(), "accepted a/1\ndone a/1\ndone a/1\n"), path() + ":3: program a/1 done twice\n");
}

TEST_F(JournalTest, RefusesRecordsThatWouldCorruptIt) {
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_FALSE(j->record_accepted("").ok());
  EXPECT_FALSE(j->record_accepted("two words").ok());
  EXPECT_FALSE(j->record_accepted("line\nbreak").ok());
  EXPECT_FALSE(j->record_accepted(std::string(257, 'x')).ok());
  EXPECT_EQ(j->record_done("a/1").message(), "journal " + path() + ": program a/1 was never accepted");
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  EXPECT_EQ(j->record_accepted("a/1").message(), "journal " + path() + ": program a/1 was accepted before");
  ASSERT_TRUE(j->record_done("a/1").ok());
  EXPECT_EQ(j->record_done("a/1").message(), "journal " + path() + ": program a/1 is already done");
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\n");
  EXPECT_TRUE(ProgramJournal::open(path()).ok());
}

TEST_F(JournalTest, SaysWhenTheFileCannotBeOpened) {
  fs::create_directories(path("a_directory"));
  auto j = ProgramJournal::open(path("a_directory"));
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.error().message.rfind("journal " + path("a_directory") + ": cannot open: ", 0), 0u)
      << j.error().message;
}

TEST_F(JournalTest, MovesKeepTheOpenFile) {
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  ProgramJournal moved = std::move(j.value());
  ASSERT_TRUE(moved.record_accepted("a/1").ok());
  EXPECT_EQ(read(path()), "accepted a/1\n");
}

// --- faults under the journal (FaultyFileSystem) ---------------------------------

using afeis::testing::FaultyFileSystem;

std::string why(int error) { return std::strerror(error); }

TEST_F(JournalTest, AFailedRecordAcceptedLeavesItUnseenAndTheFileClean) {
  FaultyFileSystem fs;
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  fs.fail_write();
  EXPECT_EQ(j->record_accepted("a/2").message(), "journal " + path() + ": cannot write: " + why(EIO));
  EXPECT_FALSE(j->seen("a/2"));
  EXPECT_EQ(j->unfinished(), std::vector<std::string>{"a/1"});
  EXPECT_EQ(read(path()), "accepted a/1\n");

  ASSERT_TRUE(j->record_accepted("a/2").ok()) << "the same program can be recorded once the disk works";
  EXPECT_EQ(read(path()), "accepted a/1\naccepted a/2\n");
}

TEST_F(JournalTest, AFailedSyncOfRecordDoneLeavesTheProgramUnfinished) {
  FaultyFileSystem fs;
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  fs.fail_sync();
  EXPECT_EQ(j->record_done("a/1").message(), "journal " + path() + ": cannot sync: " + why(EIO));
  EXPECT_TRUE(j->seen("a/1"));
  EXPECT_FALSE(j->done("a/1"));
  EXPECT_EQ(j->unfinished(), std::vector<std::string>{"a/1"});
  EXPECT_EQ(read(path()), "accepted a/1\n") << "the written but unsynced line is taken back";

  ASSERT_TRUE(j->record_done("a/1").ok());
  EXPECT_TRUE(j->done("a/1"));
}

TEST_F(JournalTest, AFullDiskKeepsOnlyTheAcknowledgedRecords) {
  FaultyFileSystem fs;
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  fs.fill_disk_after(20);  // "accepted a/1\n" is 13 bytes; 7 of the next fit
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  EXPECT_EQ(j->record_accepted("a/2").message(), "journal " + path() + ": cannot write: " + why(ENOSPC));
  EXPECT_FALSE(j->seen("a/2"));
  EXPECT_EQ(read(path()), "accepted a/1\n");

  auto reopened = ProgramJournal::open(path());  // the real file system
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_EQ(reopened->unfinished(), std::vector<std::string>{"a/1"});

  fs.heal();
  ASSERT_TRUE(j->record_accepted("a/2").ok());
  EXPECT_EQ(read(path()), "accepted a/1\naccepted a/2\n");
}

TEST_F(JournalTest, ATornRecordThatCannotBeTakenBackIsForgottenAtTheNextOpen) {
  {
    FaultyFileSystem fs;
    auto j = ProgramJournal::open(path(), fs);
    ASSERT_TRUE(j.ok()) << j.error().message;
    ASSERT_TRUE(j->record_accepted("a/1").ok());
    fs.write_partly(5);
    fs.fail_truncate();
    EXPECT_EQ(j->record_done("a/1").message(), "journal " + path() + ": cannot write: " + why(EIO));
    EXPECT_FALSE(j->done("a/1"));
    EXPECT_EQ(read(path()), "accepted a/1\ndone ");
  }  // the service is killed here
  auto j = ProgramJournal::open(path());
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_FALSE(j->done("a/1"));
  EXPECT_EQ(j->unfinished(), std::vector<std::string>{"a/1"});
  EXPECT_TRUE(j->torn_line().has_value());
  ASSERT_TRUE(j->record_done("a/1").ok());
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\n");
}

TEST_F(JournalTest, ATornRecordThatCannotBeTakenBackDoesNotRunIntoTheNextOne) {
  FaultyFileSystem fs;
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  ASSERT_TRUE(j->record_accepted("a/1").ok());
  fs.write_partly(5);
  fs.fail_truncate();
  EXPECT_FALSE(j->record_accepted("a/2").ok());
  ASSERT_TRUE(j->record_done("a/1").ok());
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\n") << "not 'accepdone a/1', a corrupt line";
  auto reopened = ProgramJournal::open(path());
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  EXPECT_TRUE(reopened->done("a/1"));
  EXPECT_FALSE(reopened->seen("a/2"));
}

TEST_F(JournalTest, ATornLastLineThatCannotBeCutOffFailsTheNextRecordNotTheOpen) {
  write(path(), "accepted a/1\ndone a/");
  FaultyFileSystem fs;
  fs.fail_truncate();
  auto j = ProgramJournal::open(path(), fs);
  ASSERT_TRUE(j.ok()) << j.error().message;
  EXPECT_EQ(j->record_done("a/1").message(),
            "journal " + path() + ": cannot cut off an unfinished line before appending: " + why(EIO));
  EXPECT_FALSE(j->done("a/1"));
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/");
  ASSERT_TRUE(j->record_done("a/1").ok());
  EXPECT_EQ(read(path()), "accepted a/1\ndone a/1\n");
}

}  // namespace
}  // namespace afeis::vehicle
