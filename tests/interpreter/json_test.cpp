// Tests for the JSON that `afeis dryrun` prints: valid UTF-8 with every
// control character escaped, whatever the bytes of a gesture name.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "afeis/interpreter/interpreter.hpp"

namespace afeis::interpreter {
namespace {

const std::string kFffd = "\xEF\xBF\xBD";

TEST(JsonTest, JsonStringEscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(json_string("A"), "\"A\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string(std::string("\0\x01\n\r\t\x1b\x7f", 7)), "\"\\u0000\\u0001\\n\\r\\t\\u001b\\u007f\"");
}

TEST(JsonTest, JsonStringKeepsValidUtf8) {
  for (const std::string s : {"caf\xc3\xa9", "\xe2\x82\xac", "\xf0\x9f\x91\x8d", "\xef\xbf\xbf", "\xf4\x8f\xbf\xbf"}) {
    EXPECT_EQ(json_string(s), "\"" + s + "\"");
  }
}

// Each maximal ill-formed subsequence becomes one U+FFFD (Unicode 3.9, the
// W3C practice): a stray continuation byte, a truncated sequence, an
// overlong form, a surrogate, beyond U+10FFFF, a byte that starts nothing.
TEST(JsonTest, JsonStringReplacesInvalidUtf8WithReplacementCharacters) {
  EXPECT_EQ(json_string("\x80"), "\"" + kFffd + "\"");
  EXPECT_EQ(json_string("a\xc3"), "\"a" + kFffd + "\"");                  // truncated at the end
  EXPECT_EQ(json_string("\xe2\x82" "A"), "\"" + kFffd + "A\"");         // truncated: one for both
  EXPECT_EQ(json_string("\xc0\xaf"), "\"" + kFffd + kFffd + "\"");      // overlong '/'
  EXPECT_EQ(json_string("\xe0\x80\xaf"), "\"" + kFffd + kFffd + kFffd + "\"");
  EXPECT_EQ(json_string("\xed\xa0\x80"), "\"" + kFffd + kFffd + kFffd + "\"");  // U+D800
  EXPECT_EQ(json_string("\xf4\x90\x80\x80"), "\"" + kFffd + kFffd + kFffd + kFffd + "\"");
  EXPECT_EQ(json_string("\xf5\xff\xfe"), "\"" + kFffd + kFffd + kFffd + "\"");
  EXPECT_EQ(json_string("\xf0\x9f\x91" "\xf0\x9f\x91\x8d"), "\"" + kFffd + "\xf0\x9f\x91\x8d\"");
}

// Strict UTF-8 (what a JSON reader may demand) with no raw control byte.
bool is_clean_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) return false;
    std::size_t len = c < 0x80 ? 1 : c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (len == 0 || i + len > s.size()) return false;
    std::uint32_t cp = len == 1 ? c : c & (0x7F >> len);
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (b & 0x3F);
    }
    const std::uint32_t min[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

TEST(JsonTest, JsonStringOfRandomBytesIsCleanUtf8) {
  std::mt19937 rng(7);
  for (int n = 0; n < 20000; ++n) {
    std::string s(rng() % 12, '\0');
    for (char& c : s) c = static_cast<char>(rng() & 0xff);
    const std::string j = json_string(s);
    ASSERT_TRUE(is_clean_utf8(j)) << n;
  }
}

}  // namespace
}  // namespace afeis::interpreter
