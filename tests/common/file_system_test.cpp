// The POSIX FileSystem on real files, each failure given as the OS's reason;
// and FaultyFileSystem, the fake the journal tests rely on, doing what it
// says (what reaches the disk before each fault).
#include "afeis/common/file_system.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "faulty_file_system.hpp"
#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::FaultyFileSystem;
using afeis::testing::TempDir;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string why(int error) { return std::strerror(error); }

TEST(FileSystemTest, PosixOpensAppendsReadsAndCutsARealFile) {
  TempDir dir("fs");
  FileSystem& fs = FileSystem::posix();
  const std::string p = dir.file("a/b/file");
  ASSERT_TRUE(fs.create_directories(dir.file("a/b")).ok());
  ASSERT_TRUE(fs.create_directories(dir.file("a/b")).ok()) << "an existing directory is fine";

  auto first = fs.open_append(p);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_TRUE(first->created);
  EXPECT_EQ(*fs.read_all(first->file), "");
  ASSERT_TRUE(fs.write(first->file, "one\ntwo\n").ok());
  ASSERT_TRUE(fs.sync_data(first->file).ok());
  ASSERT_TRUE(fs.truncate(first->file, 4).ok());
  ASSERT_TRUE(fs.write(first->file, "three\n").ok()) << "appends at the new end";
  ASSERT_TRUE(fs.close(first->file).ok());
  EXPECT_EQ(read_file(p), "one\nthree\n");

  auto again = fs.open_append(p);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_FALSE(again->created);
  EXPECT_EQ(*fs.read_all(again->file), "one\nthree\n") << "read from the start";
  EXPECT_TRUE(fs.close(again->file).ok());
  EXPECT_TRUE(fs.sync_directory(dir.file("a/b")).ok());
}

TEST(FileSystemTest, PosixGivesTheOsReason) {
  TempDir dir("fs");
  FileSystem& fs = FileSystem::posix();
  const std::string file = dir.write("plain", "x");
  EXPECT_EQ(fs.create_directories(file + "/sub").message(), why(ENOTDIR));
  EXPECT_EQ(fs.open_append(dir.path()).error().message, why(EISDIR));
  EXPECT_EQ(fs.open_append(dir.file("no/such/dir/file")).error().message, why(ENOENT));
  EXPECT_EQ(fs.sync_directory(dir.file("absent")).message(), why(ENOENT));

  const FileSystem::File none = -1;  // no descriptor
  EXPECT_EQ(fs.write(none, "x").message(), why(EBADF));
  EXPECT_EQ(fs.sync_data(none).message(), why(EBADF));
  EXPECT_EQ(fs.truncate(none, 0).message(), why(EBADF));
  EXPECT_EQ(fs.read_all(none).error().message, why(EBADF));
  EXPECT_EQ(fs.close(none).message(), why(EBADF));
}

// A file opened through `fs`, closed at the end of the test.
class OpenFile {
 public:
  OpenFile(FileSystem& fs, const std::string& path) : fs_(fs), path_(path) {
    auto f = fs.open_append(path);
    EXPECT_TRUE(f.ok()) << f.error().message;
    file_ = f.ok() ? f->file : -1;
  }
  ~OpenFile() { fs_.close(file_); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  FileSystem::File file() const { return file_; }
  std::string content() const { return read_file(path_); }

 private:
  FileSystem& fs_;
  std::string path_;
  FileSystem::File file_;
};

TEST(FileSystemTest, FaultyFailsTheNthWriteOnceWritingNothing) {
  TempDir dir("fs");
  FaultyFileSystem fs;
  OpenFile f(fs, dir.file("file"));
  fs.fail_write(2, ENOSPC);
  EXPECT_TRUE(fs.write(f.file(), "a").ok());
  EXPECT_EQ(fs.write(f.file(), "b").message(), why(ENOSPC));
  EXPECT_TRUE(fs.write(f.file(), "c").ok()) << "once";
  EXPECT_EQ(f.content(), "ac");
  EXPECT_EQ(fs.writes(), 3);
}

TEST(FileSystemTest, FaultyWritesPartOfTheBytesThenFails) {
  TempDir dir("fs");
  FaultyFileSystem fs;
  OpenFile f(fs, dir.file("file"));
  fs.write_partly(3);
  EXPECT_EQ(fs.write(f.file(), "abcdef").message(), why(EIO));
  EXPECT_EQ(f.content(), "abc");
}

TEST(FileSystemTest, FaultyFillsTheDiskAfterNBytesUntilHealed) {
  TempDir dir("fs");
  FaultyFileSystem fs;
  OpenFile f(fs, dir.file("file"));
  fs.fill_disk_after(5);
  EXPECT_TRUE(fs.write(f.file(), "abc").ok());
  EXPECT_EQ(fs.write(f.file(), "defg").message(), why(ENOSPC));
  EXPECT_EQ(f.content(), "abcde") << "what fits is written";
  EXPECT_EQ(fs.write(f.file(), "h").message(), why(ENOSPC)) << "still full";
  fs.heal();
  EXPECT_TRUE(fs.write(f.file(), "h").ok());
  EXPECT_EQ(f.content(), "abcdeh");
}

TEST(FileSystemTest, FaultyFailsASyncOrATruncateAndLeavesTheFileAlone) {
  TempDir dir("fs");
  FaultyFileSystem fs;
  OpenFile f(fs, dir.file("file"));
  ASSERT_TRUE(fs.write(f.file(), "abc").ok());
  fs.fail_sync();
  EXPECT_EQ(fs.sync_data(f.file()).message(), why(EIO));
  EXPECT_TRUE(fs.sync_data(f.file()).ok());
  fs.fail_truncate(1, EROFS);
  EXPECT_EQ(fs.truncate(f.file(), 1).message(), why(EROFS));
  EXPECT_EQ(f.content(), "abc");
  EXPECT_TRUE(fs.truncate(f.file(), 1).ok());
  EXPECT_EQ(f.content(), "a");
  EXPECT_EQ(fs.syncs(), 2);
  EXPECT_EQ(fs.truncates(), 2);
}

}  // namespace
}  // namespace afeis
