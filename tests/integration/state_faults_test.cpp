// The services' state directory at fault, with real processes. A corrupt
// and a torn journal line at start: each service starts, logs what it skipped
// with file and line, and keeps the rest. A full disk, for real: the interpreter (or the
// vehicle) runs with its state directory on a 16 KiB tmpfs mounted in a
// private mount namespace of its own (`unshare -m`: the mount exists only for
// that process and goes with it, whatever the test does), the test fills the
// tmpfs through /proc/PID/root, the diver signs, and then the space comes
// back (docs/faults.md, "A full disk"). Needs root, as CI runs; without it
// the tests fail saying so. DDS domains 53 to 55.
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "system.hpp"

namespace afeis::services {
namespace {

constexpr std::size_t kPage = 4096;

// Lines that fill exactly one tmpfs page: `lines`, then padding made by
// `pad(n)` (valid lines of n bytes, newlines included, for every n from
// `min_pad` to 2 * min_pad - 1 that the page leaves), so that the next append
// needs a new page.
std::string one_page(const std::string& lines, std::size_t min_pad, const std::function<std::string(std::size_t)>& pad) {
  std::string out = lines;
  while (kPage - out.size() >= 2 * min_pad) out += pad(min_pad);
  if (out.size() < kPage) out += pad(kPage - out.size());
  EXPECT_EQ(out.size(), kPage);
  return out;
}

class FullDiskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A clear failure, not a skip: CI runs as root and must run this.
    ASSERT_EQ(geteuid(), 0u) << "this test mounts a tmpfs in a private mount namespace (unshare -m) and needs root; "
                                "CI runs as root";
  }

  // `run` (afeis ARGS) as an exec: service inside its own mount namespace,
  // with a 16 KiB tmpfs on `dir_` holding `seed_name` = `seed`.
  ServiceSpec unshared(const std::string& name, std::vector<std::string> run, int domain, const std::string& seed_name,
                       const std::string& seed) {
    const std::string seed_file = seed_dir_.write(seed_name, seed);
    ServiceSpec s;
    s.name = name;
    s.exec = {"unshare", "--mount", "--propagation", "private", "sh", "-c",
              "mount -t tmpfs -o size=16k afeis-full-disk \"$0\" && cp \"$1\" \"$0\"/ && shift && exec \"$@\"",
              dir_.path(), seed_file, AFEIS_BINARY};
    run.insert(run.end(), {"--state-dir", dir_.path(), "--domain", std::to_string(domain), "--profiles",
                           kRoot + "/deploy/afeis-profiles.xml", "--log-level", "info"});
    s.exec.insert(s.exec.end(), run.begin(), run.end());
    return s;
  }

  // The state directory as the service sees it, through its own root.
  std::string inside(System& sys, const std::string& service, const std::string& file) {
    const auto pid = sys.launcher().pid(service);
    EXPECT_TRUE(pid.has_value());
    return "/proc/" + std::to_string(pid.value_or(0)) + "/root" + dir_.file(file);
  }

  // Fills the service's tmpfs to the last page with a file of its own.
  void fill(System& sys, const std::string& service) {
    const std::string filler = inside(sys, service, "filler");
    std::FILE* f = std::fopen(filler.c_str(), "wb");
    ASSERT_NE(f, nullptr) << filler << ": " << std::strerror(errno);
    const std::string block(kPage, 'x');
    std::size_t written = 0;
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) written += block.size();
    std::fclose(f);
    EXPECT_GT(written, 0u);
    EXPECT_LT(written, 16u * 1024) << "the tmpfs is not the one mounted for the service";
  }
  void free_space(System& sys, const std::string& service) {
    ASSERT_EQ(std::remove(inside(sys, service, "filler").c_str()), 0) << std::strerror(errno);
  }

  static std::string read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  afeis::testing::TempDir dir_{"full_disk"};        // the mount point (empty outside the namespace)
  afeis::testing::TempDir seed_dir_{"full_disk_seed"};  // the journal the service starts from
};

TEST_F(FullDiskTest, TheInterpreterRefusesSignalsKeepsWhatItHasAndRecoversWhenSpaceReturns) {
  System sys("", 53);
  // What it has: function 1 (DOWN 1; SNAPSHOT), journalled, to the end of a page.
  std::string def;
  std::int64_t t = now_ns() / 1000000 - 20000;
  for (const char* g : {"A", "1", "D", "thumb_down", "1", "D", "l_shape", "B"}) {
    def += "signal " + std::to_string(t += 500) + " " + g + "\n";
  }
  // "program 1" ... "program 1000000000": ids handed out long ago.
  const std::string journal = one_page(def, 10, [](std::size_t n) {
    return "program 1" + std::string(n - 10, '0') + "\n";
  });
  sys.start({System::vehicle("sim-1"),
             unshared("interpreter", {"interpreter", "--keymaps", kRoot + "/keymaps/field"}, 53, "interpreter.signals",
                      journal)});
  sys.wait_ready({"sim-1"});
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && it->second.functions().size() == 1;
  }, 10s));
  const std::string journal_inside = inside(sys, "interpreter", "interpreter.signals");
  ASSERT_EQ(read(journal_inside), journal);

  fill(sys, "interpreter");
  const std::size_t before = sys.observer().signals().size();
  sys.sign("A 1 A C 1 B");  // BEGIN 1 DO CALL 1 END
  const auto& signals = sys.observer().signals();
  ASSERT_EQ(signals.size(), before + 6);
  for (std::size_t i = before; i < signals.size(); ++i) {
    EXPECT_EQ(signals[i].disposition(), msg::DISPOSITION_REJECTED) << i;
  }
  ASSERT_NE(sys.state(), nullptr);
  const std::string error = sys.state()->last_error().to_string();
  EXPECT_NE(error.find("refused: journal " + dir_.file("interpreter.signals") + ": cannot write: No space left on device"),
            std::string::npos)
      << error;
  EXPECT_NE(sys.log().find("error: signal 8 (A) refused: journal " + dir_.file("interpreter.signals")),
            std::string::npos)
      << sys.log();
  EXPECT_EQ(sys.state()->functions().size(), 1u) << "what it had is kept";
  EXPECT_EQ(sys.state()->pending().size(), 0u);
  EXPECT_EQ(read(journal_inside), journal) << "not a byte written, not half a line";

  free_space(sys, "interpreter");
  sys.sign("A 1 A C 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 1; SNAPSHOT"; }, 20s))
      << executed(sys.observer(), "sim-1");
  const std::string after = read(journal_inside);
  ASSERT_EQ(after.substr(0, journal.size()), journal);
  EXPECT_EQ(std::count(after.begin() + static_cast<long>(journal.size()), after.end(), '\n'), 6);
  EXPECT_NE(after.find(" B program "), std::string::npos) << after.substr(journal.size());
}

TEST_F(FullDiskTest, TheVehicleRefusesAProgramItCannotJournalAndRunsTheNextWhenSpaceReturns) {
  System sys("", 54);
  // Programs run long ago, journalled to the end of a page: pairs
  // "accepted ID\ndone ID\n" of 16 + 2 * |ID| bytes (a page is an even count).
  const std::string journal = one_page("", 40, [](std::size_t n) {
    const std::string id = "old/" + std::string((n - 16) / 2 - 4, '1');
    return "accepted " + id + "\ndone " + id + "\n";
  });
  ASSERT_EQ(journal.size(), kPage);
  sys.start({unshared("vehicle-sim-1",
                      {"vehicle", "--adapter", "sim", "--id", "sim-1", "--time-scale", "4"}, 54, "sim-1.programs",
                      journal),
             System::interpreter()});
  sys.wait_ready({"sim-1"});
  fill(sys, "vehicle-sim-1");
  sys.sign("A 1 A thumb_down 1 B");  // BEGIN 1 DO DOWN 1 END
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto p = o.programs().find("interpreter/1");
    return p != o.programs().end() && !p->second.ack_log.empty();
  }, 10s));
  const msg::ProgramAck& ack = sys.observer().programs().at("interpreter/1").ack_log.front();
  EXPECT_EQ(ack.kind(), msg::ACK_REJECTED);
  EXPECT_NE(ack.reason().to_string().find("cannot journal the program: journal " + dir_.file("sim-1.programs") +
                                          ": cannot write: No space left on device"),
            std::string::npos)
      << ack.reason().to_string();
  EXPECT_NE(sys.state()->last_error().to_string().find("sim-1 rejected program interpreter/1: cannot journal"),
            std::string::npos);
  EXPECT_EQ(read(inside(sys, "vehicle-sim-1", "sim-1.programs")), journal);

  free_space(sys, "vehicle-sim-1");
  sys.sign("A 1 A thumb_down 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 1"; }, 20s))
      << executed(sys.observer(), "sim-1");
  EXPECT_EQ(read(inside(sys, "vehicle-sim-1", "sim-1.programs")), journal + "accepted interpreter/2\ndone interpreter/2\n");
}

TEST(JournalAtStartTest, ACorruptAndATornLineAreSkippedNamedAndTheRestIsKept) {
  System sys("", 55);
  // Function 1 (DOWN 1; SNAPSHOT) with a damaged line in its middle that
  // held nothing it needs, and a write cut off by a kill at the end.
  std::string def;
  std::int64_t t = now_ns() / 1000000 - 20000;
  int n = 0;
  for (const char* g : {"A", "1", "D", "thumb_down", "1", "D", "l_shape", "B"}) {
    def += "signal " + std::to_string(t += 500) + " " + g + "\n";
    if (++n == 2) def += "signal 17x\x7f A\n";
  }
  sys.state_dir().write("interpreter.signals", def + "sig");
  sys.state_dir().write("sim-1.programs", "accepted old/1\nacc\xffpted old/2\ndone old/1\n");
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  const std::string journal = sys.state_dir().file("interpreter.signals");
  const std::string programs = sys.state_dir().file("sim-1.programs");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && it->second.functions().size() == 1;
  }, 10s));
  const std::string log = sys.log();
  EXPECT_NE(log.find(journal + ":3: bad line 'signal 17x\\x7f A': the signal time '17x\\x7f' is not a whole number"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("; skipped, the other lines are kept"), std::string::npos) << log;
  EXPECT_NE(log.find("journal " + journal + ":10: ignoring an unfinished last line of 3 bytes 'sig'"), std::string::npos)
      << log;
  EXPECT_NE(log.find(programs + ":2: corrupt line 'acc\\xffpted old/2', expected 'accepted ID' or 'done ID'; "
                                "skipped, the other lines are kept"),
            std::string::npos)
      << log;
  // What was kept works: the function is called, the vehicle runs it.
  sys.sign("A 1 A C 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 1; SNAPSHOT"; }, 20s))
      << executed(sys.observer(), "sim-1");
}

}  // namespace
}  // namespace afeis::services
