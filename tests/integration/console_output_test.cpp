// The console, a real DDS participant, whose standard output cannot be
// written (a full disk): it stops and says so instead of running on blind.
// An integration test: it starts a participant (label integration, domain 229).
#include <gtest/gtest.h>

#include "run_afeis.hpp"

namespace {

TEST(ConsoleOutputTest, TheConsoleStopsWhenItsOutputCannotBeWritten) {
  const afeis::testing::Outcome r = afeis::testing::run_afeis_stdout_to("console --domain 229 --duration 20", "/dev/full");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("the standard output cannot be written; stopping"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("afeis console: cannot write the standard output"), std::string::npos) << r.out;
}

}  // namespace
