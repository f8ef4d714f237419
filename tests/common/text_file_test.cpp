// Tests for the one reader of text inputs and the quoting of input bytes in
// messages: what is refused (with the OS's reason), what is normalized, what
// a message may show.
#include "afeis/common/text_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "as_nobody.hpp"
#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::TempDir;
namespace fs = std::filesystem;

std::string error_of(const std::string& path) {
  auto r = read_text_file(path, "test file");
  EXPECT_FALSE(r.ok()) << path;
  return r.ok() ? "" : r.error().message;
}

TEST(TextFileTest, ReadsARegularFileAndALinkToOne) {
  const TempDir dir("text");
  const std::string path = dir.write("a.txt", "one\ntwo");
  fs::create_symlink(path, dir.file("link.txt"));
  for (const std::string& p : {path, dir.file("link.txt")}) {
    auto r = read_text_file(p, "test file");
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(*r, "one\ntwo");
  }
  auto empty = read_text_file(dir.write("empty.txt", ""), "test file");
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(*empty, "");
}

TEST(TextFileTest, RefusesWhatIsNotARegularFileNamingThePathAndTheReason) {
  const TempDir dir("text");
  fs::create_symlink(dir.file("loop"), dir.file("loop"));
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
  dir.write("file", "x");
  EXPECT_EQ(error_of(dir.path()), dir.path() + ": cannot read the test file: Is a directory");
  EXPECT_EQ(error_of(dir.file("missing")), dir.file("missing") + ": cannot read the test file: No such file or directory");
  EXPECT_EQ(error_of(dir.file("file") + "/x"), dir.file("file") + "/x: cannot read the test file: Not a directory");
  EXPECT_EQ(error_of(dir.file("loop")), dir.file("loop") + ": cannot read the test file: Too many levels of symbolic links");
  // Refused without being opened for reading: that open would wait for a writer.
  EXPECT_EQ(error_of(dir.file("fifo")), dir.file("fifo") + ": cannot read the test file: not a regular file (a FIFO)");
  EXPECT_EQ(error_of("/dev/null"), "/dev/null: cannot read the test file: not a regular file (a character device)");
  EXPECT_EQ(error_of(""), ": cannot read the test file: No such file or directory");

  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock = dir.file("sock");
  ASSERT_LT(sock.size(), sizeof addr.sun_path);
  std::strcpy(addr.sun_path, sock.c_str());
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(error_of(sock), sock + ": cannot read the test file: not a regular file (a socket)");
  ::close(s);
}

TEST(TextFileTest, NamesPermissionDenied) {
  const TempDir dir("text");
  const std::string path = dir.write("locked", "x");
  fs::permissions(path, fs::perms::none);
  // As root in a child that drops to nobody: root reads every file.
  const int code = afeis::testing::as_nobody(
      [&] { return error_of(path) == path + ": cannot read the test file: Permission denied" ? 0 : 1; });
  EXPECT_EQ(code, 0) << "the message was not 'Permission denied' for " << path;
}

TEST(TextFileTest, RefusesAFileLargerThanTheLimit) {
  const TempDir dir("text");
  const std::string path = dir.write("huge.txt", "");
  fs::resize_file(path, kMaxTextFileBytes + 1);  // sparse: no disk used
  EXPECT_EQ(error_of(path), path + ": cannot read the test file: larger than 64 MiB, the most a text input may be");
}

TEST(TextFileTest, GivesTheReasonAloneToACallerThatNamesTheFile) {
  auto r = read_text_file_or_reason("/nonexistent/afeis.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "No such file or directory");
}

// Standard input is read alike, whatever it is (a pipe here); `< DIR`
// gives a descriptor whose read fails, and that is named.
TEST(TextFileTest, ReadsADescriptorToItsEndOrNamesTheReason) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  ASSERT_EQ(::write(p[1], "\xEF\xBB\xBF" "A 1\r\n", 8), 8);
  ::close(p[1]);
  auto r = read_text_input(p[0], "standard input", "program");
  ::close(p[0]);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, "A 1\n");

  const TempDir dir("text");
  const int d = ::open(dir.path().c_str(), O_RDONLY);
  ASSERT_GE(d, 0);
  auto e = read_text_input(d, "standard input", "program");
  ::close(d);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message, "standard input: cannot read the program: Is a directory");
}

TEST(TextFileTest, SkipsAByteOrderMarkAndTurnsCrlfIntoLf) {
  const TempDir dir("text");
  auto r = read_text_file(dir.write("bom.txt", "\xEF\xBB\xBF" "a\r\nb\rc\r\n\r\n"), "test file");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "a\nb\rc\n\n");  // a lone CR stays: it is no line end
  EXPECT_EQ(normalize_text("\xEF\xBB\xBF"), "");
  EXPECT_EQ(normalize_text("x\xEF\xBB\xBF"), "x\xEF\xBB\xBF");  // only at the start
  EXPECT_EQ(normalize_text("\r"), "\r");
  EXPECT_EQ(normalize_text(std::string("a\0b", 3)), std::string("a\0b", 3));
}

TEST(TextFileTest, EscapesEveryByteButPrintableAscii) {
  EXPECT_EQ(quote_input("Q7"), "'Q7'");
  EXPECT_EQ(quote_input(""), "''");
  EXPECT_EQ(quote_input(std::string("\0\x01\x1b[31m\x7f\x80\xff", 10)), "'\\x00\\x01\\x1b[31m\\x7f\\x80\\xff'");
  EXPECT_EQ(quote_input("a\\x41"), "'a\\\\x41'");  // a backslash in the input cannot pose as an escape
  EXPECT_EQ(quote_input("caf\xc3\xa9"), "'caf\\xc3\\xa9'");
  EXPECT_EQ(escape_input("tab\there"), "tab\\x09here");
}

TEST(TextFileTest, CutsALongInputWithAnEllipsis) {
  const std::string forty(40, 'a');
  EXPECT_EQ(quote_input(forty), "'" + forty + "'");
  EXPECT_EQ(quote_input(forty + "b"), "'" + forty + "'... (41 bytes)");
  EXPECT_EQ(escape_input(forty + "b"), forty + "...");
  EXPECT_EQ(quote_input("abcdef", 3), "'abc'... (6 bytes)");
  // The limit counts what is shown, and never cuts an escape in half.
  std::string ten;
  for (int i = 0; i < 10; ++i) ten += "\\xff";
  EXPECT_EQ(quote_input(std::string(50, '\xff')), "'" + ten + "'... (50 bytes)");
  EXPECT_EQ(quote_input("ab\xff", 5), "'ab'... (3 bytes)");
  EXPECT_EQ(quote_input("ab\xff", 6), "'ab\\xff'");
}

}  // namespace
}  // namespace afeis
