// Tests for the lexer's readings of a gesture and its messages.
#include "afeis/interpreter/lexer.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace afeis::interpreter {
namespace {

Keymap keymap() {
  std::vector<Diagnostic> problems;
  Keymap km = parse_keymap(
      "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n[fn]\n1=LEFT\nQ=\n[param]\n1=1\n", "k.ini", 0,
      &problems);
  EXPECT_TRUE(problems.empty());
  return km;
}

TEST(LexerTest, DescribeSaysEveryMeaningOfAGesture) {
  const Keymap km = keymap();
  EXPECT_EQ(describe(km, "E"), "'E' (PARAM_SEP)");
  EXPECT_EQ(describe(km, "1"), "'1' (LEFT / digit 1)");
  EXPECT_EQ(describe(km, "Q"), "'Q' (no meaning)");
  EXPECT_EQ(gestures_for(km, SymbolKind::kDigit), (std::vector<std::string>{"1"}));
}

// A gesture name comes from a recognizer or a file: whatever its bytes, the
// message shows them escaped and cut.
TEST(LexerTest, DescribeQuotesAGestureNameEscapedAndCut) {
  const Keymap km = keymap();
  EXPECT_EQ(describe(km, "\x1b[31m\xff"), "'\\x1b[31m\\xff' (no meaning)");
  EXPECT_EQ(describe(km, std::string(50, 'Z')), "'" + std::string(40, 'Z') + "'... (50 bytes) (no meaning)");
}

}  // namespace
}  // namespace afeis::interpreter
