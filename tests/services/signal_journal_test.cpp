// The signal journal's line format: every line the interpreter writes reads
// back as it was, and a line it would not have written (a number out of
// range, a missing field, something after the last) is refused, naming the
// field.
#include "signal_journal.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace afeis::services {
namespace {

// The error parse_signal_journal_line gives for `line` ("" if none).
std::string refusal(const std::string& line) {
  auto e = parse_signal_journal_line(line);
  return e.ok() ? "" : e.error().message;
}

TEST(SignalJournalTest, ReadsBackWhatItWrites) {
  auto s = parse_signal_journal_line(signal_line(1765965600123, "A"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(std::holds_alternative<SignalEntry>(*s));
  EXPECT_EQ(std::get<SignalEntry>(*s).t_ms, 1765965600123);
  EXPECT_EQ(std::get<SignalEntry>(*s).gesture, "A");

  auto p = parse_signal_journal_line(program_line(42));
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE(std::holds_alternative<ProgramEntry>(*p));
  EXPECT_EQ(std::get<ProgramEntry>(*p).seq, 42u);
}

TEST(SignalJournalTest, ASignalAndTheProgramItSentAreOneLine) {
  EXPECT_EQ(signal_line(1000, "B", 7), "signal 1000 B program 7");
  EXPECT_EQ(signal_line(1000, "B", 0), "signal 1000 B") << "0: it sent none";
  auto s = parse_signal_journal_line("signal 1000 B program 7");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(std::get<SignalEntry>(*s).gesture, "B");
  EXPECT_EQ(std::get<SignalEntry>(*s).program_seq, 7u);
  EXPECT_EQ(std::get<SignalEntry>(*parse_signal_journal_line("signal 1000 B")).program_seq, 0u);
}

TEST(SignalJournalTest, ABadProgramPartOfASignalLineIsRefused) {
  EXPECT_EQ(refusal("signal 1000 B program"), "bad line 'signal 1000 B program': no program sequence number after "
                                              "'program'");
  EXPECT_EQ(refusal("signal 1000 B program 0"),
            "bad line 'signal 1000 B program 0': the program sequence number '0' is not a whole number from 1 to "
            "9007199254740991");
  EXPECT_EQ(refusal("signal 1000 B programme 3"),
            "bad line 'signal 1000 B programme 3': trailing ' programme 3' after the gesture");
  EXPECT_EQ(refusal("signal 1000 B program 3 4"),
            "bad line 'signal 1000 B program 3 4': trailing ' 4' after the program sequence number");
}

TEST(SignalJournalTest, ReadsTheEndsOfEachRange) {
  EXPECT_TRUE(parse_signal_journal_line("signal 0 A").ok());
  EXPECT_TRUE(parse_signal_journal_line("signal 253402300799999 A").ok()) << "9999-12-31T23:59:59.999Z";
  EXPECT_TRUE(parse_signal_journal_line("program 1").ok());
  EXPECT_TRUE(parse_signal_journal_line("program 9007199254740991").ok()) << "2^53 - 1";
  EXPECT_TRUE(parse_signal_journal_line("signal 10 " + std::string(64, 'G')).ok());
}

TEST(SignalJournalTest, ANegativeOrHugeProgramNumberIsRefusedNotWrapped) {
  EXPECT_EQ(refusal("program -5"),
            "bad line 'program -5': the program sequence number '-5' is not a whole number from 1 to "
            "9007199254740991");
  EXPECT_EQ(refusal("program 18446744073709551615"),
            "bad line 'program 18446744073709551615': the program sequence number '18446744073709551615' is not a "
            "whole number from 1 to 9007199254740991")
      << "the ++ of the next program would wrap to 0";
  EXPECT_EQ(refusal("program 18446744073709551616"),
            "bad line 'program 18446744073709551616': the program sequence number '18446744073709551616' is not a "
            "whole number from 1 to 9007199254740991");
  EXPECT_EQ(refusal("program 9007199254740992"),
            "bad line 'program 9007199254740992': the program sequence number '9007199254740992' is not a whole "
            "number from 1 to 9007199254740991");
  EXPECT_EQ(refusal("program 0"),
            "bad line 'program 0': the program sequence number '0' is not a whole number from 1 to "
            "9007199254740991")
      << "the first program is 1";
  EXPECT_NE(refusal("program +5"), "");
  EXPECT_NE(refusal("program 0x10"), "");
  EXPECT_NE(refusal("program 5.0"), "");
}

TEST(SignalJournalTest, ASignalTimeOutOfRangeIsRefused) {
  EXPECT_EQ(refusal("signal -5 A"),
            "bad line 'signal -5 A': the signal time '-5' is not a whole number of ms from 0 to 253402300799999 "
            "(since the Unix epoch, up to the year 9999)");
  EXPECT_EQ(refusal("signal 253402300800000 A"),
            "bad line 'signal 253402300800000 A': the signal time '253402300800000' is not a whole number of ms "
            "from 0 to 253402300799999 (since the Unix epoch, up to the year 9999)");
  EXPECT_EQ(refusal("signal 9223372036854775808 A"),
            "bad line 'signal 9223372036854775808 A': the signal time '9223372036854775808' is not a whole number "
            "of ms from 0 to 253402300799999 (since the Unix epoch, up to the year 9999)")
      << "past int64";
  EXPECT_NE(refusal("signal 10ms A"), "");
}

TEST(SignalJournalTest, TrailingGarbageIsRefused) {
  EXPECT_EQ(refusal("program 5 x"), "bad line 'program 5 x': trailing ' x' after the program sequence number");
  EXPECT_EQ(refusal("program 5 "), "bad line 'program 5 ': trailing ' ' after the program sequence number");
  EXPECT_EQ(refusal("program 5abc"),
            "bad line 'program 5abc': the program sequence number '5abc' is not a whole number from 1 to "
            "9007199254740991");
  EXPECT_EQ(refusal("signal 10 A B"), "bad line 'signal 10 A B': trailing ' B' after the gesture");
  EXPECT_EQ(refusal("signal 10 A\r"),
            "bad line 'signal 10 A\\x0d': the gesture 'A\\x0d' is not 1 to 64 printable characters")
      << "a line edited on another system";
}

TEST(SignalJournalTest, AMissingFieldIsNamed) {
  EXPECT_EQ(refusal("program"), "bad line 'program': no program sequence number after 'program'");
  EXPECT_EQ(refusal("program  5"), "bad line 'program  5': no program sequence number after 'program'");
  EXPECT_EQ(refusal("signal"), "bad line 'signal': no signal time after 'signal'");
  EXPECT_EQ(refusal("signal 10"), "bad line 'signal 10': no gesture after the signal time");
  EXPECT_EQ(refusal("signal 10 "), "bad line 'signal 10 ': no gesture after the signal time");
  EXPECT_EQ(refusal("signal 10 " + std::string(65, 'G')),
            "bad line 'signal 10 " + std::string(50, 'G') + "...': the gesture '" + std::string(60, 'G') +
                "...' is not 1 to 64 printable characters");
}

TEST(SignalJournalTest, AnUnknownEntryIsNamed) {
  EXPECT_EQ(refusal("sginal 10 A"),
            "bad line 'sginal 10 A': unknown entry 'sginal', expected 'signal TIME GESTURE' or 'program SEQ'");
  EXPECT_EQ(refusal(""), "bad line '': unknown entry '', expected 'signal TIME GESTURE' or 'program SEQ'");
  EXPECT_EQ(refusal("\x1b[2Jsignal 10 A"),
            "bad line '\\x1b[2Jsignal 10 A': unknown entry '\\x1b[2Jsignal', expected 'signal TIME GESTURE' or "
            "'program SEQ'")
      << "shown escaped, so it cannot act on a terminal";
}

}  // namespace
}  // namespace afeis::services
