// The file checks under every file argument: each bad kind of path is an
// error naming it, and a check leaves nothing behind.
#include "afeis/common/files.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::TempDir;

TEST(FilesTest, ReadsAWholeFile) {
  TempDir dir("files");
  const std::string p = dir.write("a.txt", std::string("one\0two", 7));
  auto text = read_file(p);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, std::string("one\0two", 7));
}

TEST(FilesTest, ReadingADirectoryIsAnErrorNamingIt) {
  TempDir dir("files");
  auto text = read_file(dir.path());
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().message, dir.path() + ": is a directory, not a file");
  EXPECT_EQ(check_input_file(dir.path()).message(), dir.path() + ": is a directory, not a file");
}

TEST(FilesTest, ReadingAMissingFileSaysSo) {
  TempDir dir("files");
  const std::string p = dir.file("none.txt");
  EXPECT_EQ(read_file(p).error().message, p + ": cannot open: No such file or directory");
  EXPECT_EQ(check_input_file(p).message(), p + ": cannot open: No such file or directory");
}

TEST(FilesTest, AnOutputFileInAWritableFolderIsFineAndNothingIsLeft) {
  TempDir dir("files");
  EXPECT_TRUE(check_output_file(dir.file("m.afm")).ok());
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FilesTest, AnExistingOutputFileIsLeftAsItIs) {
  TempDir dir("files");
  const std::string p = dir.write("m.afm", "keep");
  EXPECT_TRUE(check_output_file(p).ok());
  EXPECT_EQ(*read_file(p), "keep");
}

TEST(FilesTest, AnOutputFileThatIsADirectoryIsAnError) {
  TempDir dir("files");
  EXPECT_EQ(check_output_file(dir.path()).message(), dir.path() + ": is a directory");
}

TEST(FilesTest, AnOutputFileInAMissingFolderIsAnErrorUnlessTheWriterMakesIt) {
  TempDir dir("files");
  const std::string p = dir.file("no/such/m.afm");
  EXPECT_EQ(check_output_file(p).message(), p + ": the folder " + dir.file("no/such") + " does not exist");
  EXPECT_TRUE(check_output_file(p, Folders::kCreated).ok());
  EXPECT_FALSE(std::filesystem::exists(dir.file("no")));
}

TEST(FilesTest, AnOutputFileWhereNoFileCanBeCreatedIsAnError) {
  EXPECT_EQ(check_output_file("/proc/x").message(), "/proc/x: cannot create files in /proc: No such file or directory");
  EXPECT_EQ(check_output_file("/proc/nope/m.afm").message(), "/proc/nope/m.afm: the folder /proc/nope does not exist");
  EXPECT_EQ(check_output_file("/proc/nope/m.afm", Folders::kCreated).message(),
            "/proc/nope/m.afm: cannot create files in /proc: No such file or directory");
}

TEST(FilesTest, AnOutputUnderAFileIsAnError) {
  TempDir dir("files");
  const std::string file = dir.write("f", "x");
  EXPECT_EQ(check_output_file(file + "/m.afm").message(), file + "/m.afm: " + file + " is not a directory");
  EXPECT_EQ(check_output_dir(file).message(), file + ": is not a directory");
  EXPECT_EQ(check_output_dir(file + "/d").message(), file + "/d: " + file + " is not a directory");
}

TEST(FilesTest, AnOutputDirectoryExistingOrToBeMadeIsFine) {
  TempDir dir("files");
  EXPECT_TRUE(check_output_dir(dir.path()).ok());
  EXPECT_TRUE(check_output_dir(dir.file("a/b")).ok());
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FilesTest, AnOutputDirectoryWhereNothingCanBeCreatedIsAnError) {
  EXPECT_EQ(check_output_dir("/proc/nope").message(), "/proc/nope: cannot create it in /proc: No such file or directory");
}

}  // namespace
}  // namespace afeis
