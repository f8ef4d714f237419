// Interop: our Fast DDS side (fastddsgen types, deploy/afeis-profiles.xml)
// against afeis-cyclone-vehicle, a vehicle in C on Cyclone DDS that shares
// nothing with us but idl/afeis.idl. Each test starts the real peer process on
// a private domain and kills it on every path; every wait is bounded.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <afeis/msg/afeis.h>
#include <afeis/msg/afeisPubSubTypes.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "eventually.hpp"
#include "temp_dir.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace msg = afeis::msg;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;
using afeis::testing::eventually;
using namespace std::chrono_literals;

const std::string kProfiles = std::string(AFEIS_SOURCE_DIR) + "/deploy/afeis-profiles.xml";

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A private domain per test process: ctest runs the tests in parallel.
int private_domain() { return 100 + static_cast<int>(::getpid() % 100); }

// The peer process: started in the constructor, SIGKILLed in the destructor
// unless it has been reaped. Its stdout and stderr go to files.
class Peer {
 public:
  // The peer inherits the environment: CYCLONEDDS_URI, when set, configures it.
  explicit Peer(std::vector<std::string> args) : out_(dir_.file("stdout")), err_(dir_.file("stderr")) {
    args.insert(args.begin(), AFEIS_CYCLONE_PEER);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int out = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out >= 0 && err >= 0) pid_ = ::fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec (Fast DDS threads).
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a crashed test
      ::dup2(out, STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    if (out >= 0) ::close(out);
    if (err >= 0) ::close(err);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;
  ~Peer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  bool started() const { return pid_ > 0; }
  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }
  std::string log() const { return "--- peer stdout:\n" + out() + "--- peer stderr:\n" + err(); }

  // Waits for `text` in the peer's stdout (or stderr).
  bool wait_for_output(const std::string& text, std::chrono::milliseconds timeout, bool in_stderr = false) const {
    return eventually([&] { return (in_stderr ? err() : out()).find(text) != std::string::npos; }, timeout);
  }

  void send_signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }

  // Waits for the peer to exit; its exit code, or -1 (still running after
  // `timeout`, or killed by a signal).
  int wait_exit(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return -1;
    int status = 0;
    pid_t r = 0;
    eventually(
        [&] {
          r = ::waitpid(pid_, &status, WNOHANG);
          return r != 0;
        },
        timeout);
    if (r != pid_) return -1;
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  afeis::testing::TempDir dir_{"cyclone"};
  std::string out_, err_;  // in dir_
  pid_t pid_ = -1;
};

// The AFEIS side: one Fast DDS participant from our profile file, the types
// registered without TypeObject/TypeInformation (see docs/cyclone-peer.md).
class FastDdsSide {
 public:
  explicit FastDdsSide(int domain) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(kProfiles) != ReturnCode::RETCODE_OK) return;
    participant_ = factory->create_participant_with_profile(domain, "afeis.participant");
    if (participant_ == nullptr) return;
    for (dds::TypeSupport* t : {&program_type_, &caps_type_, &status_type_, &ack_type_}) {
      (*t)->auto_fill_type_information(false);
      (*t)->auto_fill_type_object(false);
      if (t->register_type(participant_) != ReturnCode::RETCODE_OK) return;
    }
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    programs_ = topic("vehicle/programs", program_type_);
    caps_ = topic("vehicle/capabilities", caps_type_);
    status_ = topic("vehicle/status", status_type_);
    acks_ = topic("vehicle/acks", ack_type_);
    if (publisher_ == nullptr || subscriber_ == nullptr || !programs_ || !caps_ || !status_ || !acks_) return;
    program_writer_ = publisher_->create_datawriter_with_profile(programs_, "vehicle/programs");
    status_reader_ = subscriber_->create_datareader_with_profile(status_, "vehicle/status");
    ack_reader_ = subscriber_->create_datareader_with_profile(acks_, "vehicle/acks");
  }
  FastDdsSide(const FastDdsSide&) = delete;
  FastDdsSide& operator=(const FastDdsSide&) = delete;
  ~FastDdsSide() {
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  bool ok() const { return program_writer_ != nullptr && status_reader_ != nullptr && ack_reader_ != nullptr; }

  // Created on demand: the late-joiner test makes it after the peer wrote.
  dds::DataReader* capabilities_reader() {
    if (caps_reader_ == nullptr) caps_reader_ = subscriber_->create_datareader_with_profile(caps_, "vehicle/capabilities");
    return caps_reader_;
  }
  dds::DataReader* status_reader() { return status_reader_; }

  // The peer's programs reader and acks/status writers matched ours.
  bool matched(std::chrono::milliseconds timeout) {
    return eventually(
        [&] {
          dds::PublicationMatchedStatus pm;
          dds::SubscriptionMatchedStatus sa, ss;
          program_writer_->get_publication_matched_status(pm);
          ack_reader_->get_subscription_matched_status(sa);
          status_reader_->get_subscription_matched_status(ss);
          return pm.current_count >= 1 && sa.current_count >= 1 && ss.current_count >= 1;
        },
        timeout);
  }

  bool publish(msg::Program program) { return program_writer_->write(&program); }

  // Every ack received so far, in arrival order.
  const std::vector<msg::ProgramAck>& acks() {
    msg::ProgramAck a;
    dds::SampleInfo info;
    while (ack_reader_->take_next_sample(&a, &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data) acks_seen_.push_back(a);
    }
    return acks_seen_;
  }

  // Waits for an ack of `kind` for `program_id`; its index in acks(), or -1.
  int wait_ack(const std::string& program_id, msg::AckKind kind, std::chrono::milliseconds timeout) {
    int found = -1;
    eventually(
        [&] {
          const auto& all = acks();
          for (std::size_t i = 0; i < all.size(); ++i) {
            if (all[i].program_id() == program_id && all[i].kind() == kind) found = static_cast<int>(i);
          }
          return found >= 0;
        },
        timeout);
    return found;
  }

  int count_acks(const std::string& program_id) {
    int n = 0;
    for (const auto& a : acks()) n += a.program_id() == program_id ? 1 : 0;
    return n;
  }

  // Takes status samples of `vehicle_id` for `timeout`, or until `enough` of them.
  std::vector<msg::VehicleStatus> take_status(const std::string& vehicle_id, std::size_t enough,
                                              std::chrono::milliseconds timeout) {
    std::vector<msg::VehicleStatus> out;
    eventually(
        [&] {
          msg::VehicleStatus s;
          dds::SampleInfo info;
          while (status_reader_->take_next_sample(&s, &info) == ReturnCode::RETCODE_OK) {
            if (info.valid_data && s.vehicle_id() == vehicle_id) out.push_back(s);
          }
          return out.size() >= enough;
        },
        timeout);
    return out;
  }

 private:
  dds::Topic* topic(const std::string& name, const dds::TypeSupport& type) {
    return participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::TypeSupport program_type_{new msg::ProgramPubSubType()};
  dds::TypeSupport caps_type_{new msg::VehicleCapabilitiesPubSubType()};
  dds::TypeSupport status_type_{new msg::VehicleStatusPubSubType()};
  dds::TypeSupport ack_type_{new msg::ProgramAckPubSubType()};
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::Topic *programs_ = nullptr, *caps_ = nullptr, *status_ = nullptr, *acks_ = nullptr;
  dds::DataWriter* program_writer_ = nullptr;
  dds::DataReader *caps_reader_ = nullptr, *status_reader_ = nullptr, *ack_reader_ = nullptr;
  std::vector<msg::ProgramAck> acks_seen_;
};

msg::Command command(const std::string& name, std::vector<double> numbers = {}) {
  msg::Command c;
  c.name(name);
  std::vector<msg::Argument> args;
  for (double n : numbers) {
    msg::Argument a;
    a.is_number(true);
    a.number(n);
    args.push_back(a);
  }
  c.args(args);
  return c;
}

msg::Program program(const std::string& vehicle_id, const std::string& program_id, std::vector<msg::Command> commands,
                     msg::ProgramKind kind = msg::PROGRAM_EXECUTE) {
  static unsigned long long seq = 0;
  msg::Program p;
  p.vehicle_id(vehicle_id);
  p.program_id(program_id);
  p.interpreter_id("fastdds");
  p.seq(++seq);
  p.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                 .count());
  p.kind(kind);
  p.commands(commands);
  return p;
}

// The peer started and ready, then the Fast DDS side, matched.
class CycloneInteropTest : public ::testing::Test {
 protected:
  void start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--id", id_, "--domain", std::to_string(domain_)};
    args.insert(args.end(), extra.begin(), extra.end());
    peer_ = std::make_unique<Peer>(args);
    ASSERT_TRUE(peer_->started());
    // "ready" comes after its capabilities were written: we join late.
    ASSERT_TRUE(peer_->wait_for_output("ready on domain", 10s, true)) << peer_->log();
    side_ = std::make_unique<FastDdsSide>(domain_);
    ASSERT_TRUE(side_->ok()) << "Fast DDS side could not be created from " << kProfiles;
    ASSERT_TRUE(side_->matched(10s)) << "no match with the Cyclone peer within 10 s\n" << peer_->log();
  }

  void TearDown() override {
    side_.reset();  // our participant first: the peer is killed after
    peer_.reset();
  }

  const int domain_ = private_domain();
  const std::string id_ = "cyc-" + std::to_string(::getpid());
  std::unique_ptr<Peer> peer_;
  std::unique_ptr<FastDdsSide> side_;
};

TEST(CyclonePeerCliTest, RejectsUnknownFlagWithUsage) {
  Peer peer({"--id", "x", "--bogus", "1"});
  ASSERT_TRUE(peer.started());
  EXPECT_EQ(peer.wait_exit(10s), 2);
  EXPECT_NE(peer.err().find("unknown flag '--bogus'"), std::string::npos) << peer.err();
  EXPECT_NE(peer.err().find("usage: afeis-cyclone-vehicle --id NAME"), std::string::npos) << peer.err();
}

TEST(CyclonePeerCliTest, RequiresAnId) {
  Peer peer({"--domain", "5"});
  ASSERT_TRUE(peer.started());
  EXPECT_EQ(peer.wait_exit(10s), 2);
  EXPECT_NE(peer.err().find("--id NAME is required"), std::string::npos) << peer.err();
}

TEST(CyclonePeerCliTest, RejectsBadNumbers) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--id", "x", "--domain", "233"}, {"--id", "x", "--seconds-per-command", "-1"},
           {"--id", "x", "--exit-after-programs", "0"}, {"--id", "x", "--domain"}}) {
    Peer peer(args);
    ASSERT_TRUE(peer.started());
    EXPECT_EQ(peer.wait_exit(10s), 2) << args[2];
  }
}

TEST_F(CycloneInteropTest, CapabilitiesReachALateJoiner) {
  ASSERT_NO_FATAL_FAILURE(start());
  dds::DataReader* reader = side_->capabilities_reader();
  ASSERT_NE(reader, nullptr);
  msg::VehicleCapabilities caps;
  bool got = false;
  ASSERT_TRUE(eventually(
      [&] {
        dds::SampleInfo info;
        while (!got && reader->take_next_sample(&caps, &info) == ReturnCode::RETCODE_OK) {
          got = info.valid_data && caps.vehicle_id() == id_;
        }
        return got;
      },
      10s))
      << "no vehicle/capabilities from the peer (transient local)\n" << peer_->log();
  EXPECT_EQ(caps.kind(), "cyclone-c");
  EXPECT_GT(caps.stamp_ns(), 0);
  std::vector<std::string> names;
  for (const auto& c : caps.commands()) names.push_back(c.name().to_string());
  EXPECT_EQ(names, (std::vector<std::string>{"DOWN", "UP", "FORWARD", "SNAPSHOT"}));
  ASSERT_EQ(caps.commands().size(), 4u);
  const msg::CommandSpec& down = caps.commands()[0];
  EXPECT_EQ(down.min_args(), 1);
  EXPECT_EQ(down.max_args(), 1);
  ASSERT_EQ(down.args().size(), 1u);
  EXPECT_EQ(down.args()[0].unit(), "m");
  EXPECT_EQ(down.args()[0].min(), 0.0);
  EXPECT_EQ(down.args()[0].max(), 100.0);
  EXPECT_TRUE(down.args()[0].names().empty());
  const msg::CommandSpec& snapshot = caps.commands()[3];
  EXPECT_EQ(snapshot.min_args(), 0);
  EXPECT_EQ(snapshot.max_args(), 1);
}

TEST_F(CycloneInteropTest, StatusArrivesEveryFifthOfASecond) {
  ASSERT_NO_FATAL_FAILURE(start());
  const auto t0 = Clock::now();
  const auto status = side_->take_status(id_, 6, 5s);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_GE(status.size(), 6u) << peer_->log();
  // 6 samples at 0.2 s: about 1 s (the first may be waiting already).
  EXPECT_LT(seconds, 2.5);
  for (std::size_t i = 1; i < status.size(); ++i) EXPECT_GT(status[i].seq(), status[i - 1].seq());
  const auto& s = status.back();
  EXPECT_EQ(s.mode(), msg::MODE_IDLE);
  EXPECT_EQ(s.depth(), 0.0);
  EXPECT_EQ(s.command_index(), -1);
  EXPECT_EQ(s.program_id(), "");
  EXPECT_FLOAT_EQ(s.battery(), 1.0f);
}

TEST_F(CycloneInteropTest, ProgramForItsIdIsAcceptedThenCompleted) {
  ASSERT_NO_FATAL_FAILURE(start());
  const auto t0 = Clock::now();
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/1", {command("DOWN", {2}), command("SNAPSHOT")})));
  const int accepted = side_->wait_ack("fastdds/1", msg::ACK_ACCEPTED, 5s);
  ASSERT_GE(accepted, 0) << peer_->log();
  const int completed = side_->wait_ack("fastdds/1", msg::ACK_COMPLETED, 5s);
  ASSERT_GE(completed, 0) << peer_->log();
  EXPECT_LT(accepted, completed);
  // Two commands at 0.2 s each.
  EXPECT_GE(Clock::now() - t0, 350ms);
  const auto& acks = side_->acks();
  EXPECT_EQ(acks[static_cast<std::size_t>(accepted)].vehicle_id(), id_);
  EXPECT_LT(acks[static_cast<std::size_t>(accepted)].seq(), acks[static_cast<std::size_t>(completed)].seq());
  EXPECT_EQ(side_->count_acks("fastdds/1"), 2);

  // Its status tells what it did: 2 m down, one photo.
  bool done = false;
  eventually(
      [&] {
        for (const auto& s : side_->take_status(id_, 1, 300ms)) {
          done = s.program_id() == "fastdds/1" && s.mode() == msg::MODE_IDLE && s.snapshots() == 1 &&
                 std::abs(s.depth() - 2.0) < 1e-9;
        }
        return done;
      },
      3s);
  EXPECT_TRUE(done) << "no status with depth 2 and one snapshot after fastdds/1";
  EXPECT_TRUE(peer_->wait_for_output("program fastdds/1 for " + id_ + ": DOWN 2; SNAPSHOT\n", 1s)) << peer_->log();
  EXPECT_TRUE(peer_->wait_for_output("ack fastdds/1 COMPLETED\n", 1s)) << peer_->log();
}

TEST_F(CycloneInteropTest, ProgramForAnotherVehicleIsIgnored) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_TRUE(side_->publish(program("other-" + id_, "fastdds/other", {command("DOWN", {1})})));
  // The peer received it (it says so) and did not ack.
  EXPECT_TRUE(peer_->wait_for_output("program fastdds/other for other-" + id_ + ": not for " + id_, 5s))
      << peer_->log();
  // The channel works: a program for it, sent after, is acked. The peer's
  // acks are one reliable instance, delivered in order: once this one is
  // here, an ack of fastdds/other would be here too.
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/mine", {command("UP", {1})})));
  ASSERT_GE(side_->wait_ack("fastdds/mine", msg::ACK_COMPLETED, 5s), 0) << peer_->log();
  EXPECT_EQ(side_->count_acks("fastdds/other"), 0);
  for (const auto& a : side_->acks()) EXPECT_EQ(a.vehicle_id(), id_);
}

TEST_F(CycloneInteropTest, ProgramForAllRunsOnceOnly) {
  ASSERT_NO_FATAL_FAILURE(start());
  const auto p = program("*", "fastdds/all", {command("FORWARD", {3})});
  ASSERT_TRUE(side_->publish(p));
  ASSERT_GE(side_->wait_ack("fastdds/all", msg::ACK_COMPLETED, 5s), 0) << peer_->log();
  ASSERT_TRUE(side_->publish(p));  // the same program id again
  EXPECT_TRUE(peer_->wait_for_output("program fastdds/all for *: seen before, ignored", 5s)) << peer_->log();
  // A program sent after the repeat is acked after anything the repeat
  // caused (the acks are one reliable instance, delivered in order).
  ASSERT_TRUE(side_->publish(program("*", "fastdds/after", {command("SNAPSHOT")})));
  ASSERT_GE(side_->wait_ack("fastdds/after", msg::ACK_COMPLETED, 5s), 0) << peer_->log();
  EXPECT_EQ(side_->count_acks("fastdds/all"), 2);  // ACCEPTED, COMPLETED
}

TEST_F(CycloneInteropTest, AbortStopsTheRunningProgram) {
  ASSERT_NO_FATAL_FAILURE(start({"--seconds-per-command", "1"}));
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/long", std::vector<msg::Command>(5, command("DOWN", {1})))));
  ASSERT_GE(side_->wait_ack("fastdds/long", msg::ACK_ACCEPTED, 5s), 0) << peer_->log();
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/abort", {}, msg::PROGRAM_ABORT)));
  const int aborted = side_->wait_ack("fastdds/long", msg::ACK_ABORTED, 3s);
  ASSERT_GE(aborted, 0) << peer_->log();
  EXPECT_NE(side_->acks()[static_cast<std::size_t>(aborted)].reason().to_string().find("fastdds/abort"), std::string::npos);
  // It holds where it stopped, running nothing.
  msg::VehicleStatus held;
  ASSERT_TRUE(eventually(
      [&] {
        for (const auto& s : side_->take_status(id_, 1, 0ms)) {
          if (s.mode() == msg::MODE_HOLDING) held = s;
        }
        return held.mode() == msg::MODE_HOLDING;
      },
      2s))
      << "no HOLDING status after the abort\n" << peer_->log();
  EXPECT_EQ(held.command_index(), -1);
  EXPECT_LT(held.depth(), 5.0);
  // The next program is taken as the next one: had fastdds/long still run,
  // the peer would ack it ABORTED ("replaced by"), had it finished,
  // COMPLETED. Acks arrive in order (one reliable instance), so once the new
  // one's ACCEPTED is here, any such ack of fastdds/long is too.
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/after", {command("SNAPSHOT")})));
  ASSERT_GE(side_->wait_ack("fastdds/after", msg::ACK_ACCEPTED, 5s), 0) << peer_->log();
  EXPECT_EQ(side_->count_acks("fastdds/long"), 2) << peer_->log();  // ACCEPTED, ABORTED
  EXPECT_LT(side_->wait_ack("fastdds/long", msg::ACK_COMPLETED, 0ms), 0);
}

TEST_F(CycloneInteropTest, OutOfRangeArgumentIsRejected) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/deep", {command("SNAPSHOT"), command("DOWN", {120})})));
  const int rejected = side_->wait_ack("fastdds/deep", msg::ACK_REJECTED, 5s);
  ASSERT_GE(rejected, 0) << peer_->log();
  const auto& ack = side_->acks()[static_cast<std::size_t>(rejected)];
  EXPECT_EQ(ack.command_index(), 1);
  EXPECT_NE(ack.reason().to_string().find("DOWN"), std::string::npos) << ack.reason().to_string();
  EXPECT_NE(ack.reason().to_string().find("120"), std::string::npos) << ack.reason().to_string();
  EXPECT_EQ(side_->count_acks("fastdds/deep"), 1);
}

// Instances are told apart by key hash: Fast DDS takes the one a writer sends
// inline as is, and hashes the key itself when there is none. Cyclone 0.10
// sends none by default; with Internal/GenerateKeyhash it would send the raw
// key for keys whose CDR fits 16 bytes (ids up to 11 characters), where Fast
// DDS hashes by the bound (string<64>: always MD5), and one vehicle would be
// two instances (docs/cyclone-peer.md). The id here is that short.
TEST_F(CycloneInteropTest, KeyHashesAgree) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_LE(id_.size(), 11u);
  msg::VehicleStatus s;
  dds::SampleInfo info;
  bool got = false;
  ASSERT_TRUE(eventually(
      [&] {
        while (!got && side_->status_reader()->take_next_sample(&s, &info) == ReturnCode::RETCODE_OK) {
          got = info.valid_data && s.vehicle_id() == id_;
        }
        return got;
      },
      5s));
  msg::VehicleStatusPubSubType type;
  eprosima::fastrtps::rtps::InstanceHandle_t ours;
  ASSERT_TRUE(type.getKey(&s, &ours));
  EXPECT_EQ(info.instance_handle, ours);
}

TEST_F(CycloneInteropTest, KilledPeerIsNoticedThroughLiveliness) {
  ASSERT_NO_FATAL_FAILURE(start());
  dds::DataReader* reader = side_->status_reader();
  dds::LivelinessChangedStatus lc;
  ASSERT_TRUE(eventually(
      [&] {
        reader->get_liveliness_changed_status(lc);
        return lc.alive_count == 1;
      },
      5s))
      << "the peer's status writer never became alive";
  peer_->send_signal(SIGKILL);
  const auto t0 = Clock::now();
  const bool lost = eventually(
      [&] {
        reader->get_liveliness_changed_status(lc);
        return lc.alive_count == 0;
      },
      5s);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(lost) << "liveliness still alive 5 s after SIGKILL";
  std::printf("vehicle/status liveliness lost %.2f s after SIGKILL\n", seconds);
  EXPECT_EQ(lc.not_alive_count, 1);
  // Lease 1.5 s after the last status (at most 0.2 s before the kill).
  EXPECT_LT(seconds, 3.0);
  EXPECT_GT(seconds, 0.5);
}

TEST_F(CycloneInteropTest, SigtermExitsZero) {
  ASSERT_NO_FATAL_FAILURE(start());
  peer_->send_signal(SIGTERM);
  EXPECT_EQ(peer_->wait_exit(5s), 0) << peer_->log();
  EXPECT_TRUE(peer_->wait_for_output(id_ + " stopped", 1s, true)) << peer_->log();
}

TEST_F(CycloneInteropTest, ExitsAfterKPrograms) {
  ASSERT_NO_FATAL_FAILURE(start({"--exit-after-programs", "1"}));
  ASSERT_TRUE(side_->publish(program(id_, "fastdds/last", {command("DOWN", {1})})));
  EXPECT_EQ(peer_->wait_exit(5s), 0) << peer_->log();
  // Its last ack was delivered before it left.
  EXPECT_GE(side_->wait_ack("fastdds/last", msg::ACK_COMPLETED, 2s), 0) << peer_->log();
}

}  // namespace
