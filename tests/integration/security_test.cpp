// DDS Security end to end (docs/security.md): the material `afeis security`
// makes, real secure participants (a real vehicle service and peers in this
// process), four rogue participants that must get 0 commands executed while
// the legitimate path works in the same test, a program's datagrams captured
// on the wire and sent again, and the web console's token and HTTPS.
// Domains 60-69.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include "convert.hpp"
#include "eventually.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "observer.hpp"
#include "run_afeis.hpp"
#include "temp_dir.hpp"
#include "udp_capture.hpp"
#include "web_server.hpp"

#include <httplib.h>

namespace afeis::services {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace ip = afeis::interpreter;
using afeis::testing::eventually;
using afeis::testing::TempDir;

const std::string kRoot = AFEIS_SOURCE_DIR;
const std::string kProfiles = kRoot + "/deploy/afeis-profiles.xml";

using Shell = testing::Outcome;

// Runs a shell command line; its output (stdout and stderr) and exit code.
Shell sh(const std::string& command) { return testing::run_shell(command + " 2>&1"); }

std::string afeis(const std::string& args) { return std::string(AFEIS_BINARY) + " " + args; }

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int mode_of(const std::string& path) {
  struct stat st {};
  ::stat(path.c_str(), &st);
  return static_cast<int>(st.st_mode & 0777);
}

// A deployment made by `afeis security init`.
class Deployment {
 public:
  Deployment() : dir_("sec"), path_(dir_.file("sec")) {
    const Shell r = sh(afeis("security init " + path_));
    EXPECT_EQ(r.code, 0) << r.out;
  }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  TempDir dir_;
  std::string path_;
};

CommonOptions options(int domain, const std::optional<SecurityFiles>& security) {
  CommonOptions o;
  o.domain = domain;
  o.profiles = kProfiles;
  o.security = security;
  return o;
}

msg::Program program(const std::string& id, const ip::Program& commands, bool abort = false) {
  msg::Program p;
  p.vehicle_id(abort ? kAllVehicles : "sim-1");
  p.program_id(id);
  p.interpreter_id(id.substr(0, id.find('/')));
  p.seq(1);
  p.stamp_ns(now_ns());
  p.kind(abort ? msg::PROGRAM_ABORT : msg::PROGRAM_EXECUTE);
  to_msg(commands, &p.commands());
  return p;
}

const ip::Program kDown1 = {{"DOWN", {ip::Value::of(1.0)}}};
const ip::Program kRogue = {{"DOWN", {ip::Value::of(7.0)}}, {"SNAPSHOT", {}}};

// A secure vehicle service (real process, sim-1) and, in this process, the
// legitimate interpreter's writer and a console's view (both secure).
// (Or a plain one, for the controls: no security directory.)
class SecureVehicle {
 public:
  SecureVehicle(const Deployment& d, int domain, const std::string& security_dir = "")
      : SecureVehicle(domain, security_dir.empty() ? d.path() : security_dir) {}
  SecureVehicle(int domain, const std::optional<std::string>& security_dir, const std::string& profiles = kProfiles)
      : domain_(domain) {
    CommonFlags flags;
    flags.domain = domain;
    flags.profiles = profiles;
    flags.log_level = "info";
    flags.security = security_dir;
    LauncherOptions lo;
    lo.output = [this](const std::string&, const std::string& line, bool) {
      std::lock_guard<std::mutex> lock(mu_);
      log_ += line + "\n";
    };
    lo.events = [this](const std::string& m) {
      std::lock_guard<std::mutex> lock(mu_);
      log_ += "[launch] " + m + "\n";
    };
    launcher_ = std::make_unique<Launcher>(AFEIS_BINARY, flags, lo);
    ServiceSpec v;
    v.name = "vehicle";
    v.run = {"vehicle", "--adapter", "sim", "--id", "sim-1", "--time-scale", "8", "--state-dir", state_.path()};
    v.restart = RestartPolicy::kOnFailure;
    file_.services.push_back(v);
    EXPECT_TRUE(launcher_->start(file_).ok());
  }
  ~SecureVehicle() {
    launcher_->stop(3s);
    if (::testing::Test::HasFailure()) std::cerr << "---- vehicle (domain " << domain_ << ") ----\n" << log() << "----\n";
  }

  // A console's view, with identity `f` (none: plain).
  void watch(const std::optional<SecurityFiles>& f) {
    auto node = Node::create(options(domain_, f), "security test console");
    ASSERT_TRUE(node.ok()) << node.error().message;
    console_ = std::move(*node);
    auto obs = Observer::create(*console_);
    ASSERT_TRUE(obs.ok());
    observer_ = std::move(*obs);
  }
  bool wait(const std::function<bool(const VehicleView&)>& done, std::chrono::milliseconds timeout) {
    return eventually([&] {
      observer_->poll();
      auto it = observer_->vehicles().find("sim-1");
      return it != observer_->vehicles().end() && done(it->second);
    }, timeout, 50ms);
  }
  const VehicleView& view() const { return observer_->vehicles().at("sim-1"); }
  bool up() {
    return wait([](const VehicleView& v) { return v.alive && v.capabilities.has_value(); }, 30s);
  }
  bool completed(const std::string& id, std::chrono::milliseconds timeout = 20s) {
    return wait([&](const VehicleView& v) {
      return std::find(v.completed.begin(), v.completed.end(), id) != v.completed.end();
    }, timeout);
  }
  std::string journal() const { return read(state_.file("sim-1.programs")); }
  std::string log() {
    std::lock_guard<std::mutex> lock(mu_);
    return log_;
  }
  Launcher& launcher() { return *launcher_; }

 private:
  int domain_;
  TempDir state_{"secstate"};
  LaunchFile file_;
  std::unique_ptr<Launcher> launcher_;
  std::unique_ptr<Node> console_;
  std::unique_ptr<Observer> observer_;
  std::mutex mu_;
  std::string log_;
};

// The legitimate interpreter: its identity, a vehicle/programs writer.
struct Peer {
  std::unique_ptr<Node> node;
  Writer<msg::Program>* programs = nullptr;
};
Peer peer(int domain, const std::optional<SecurityFiles>& security, const std::string& name) {
  Peer p;
  auto node = Node::create(options(domain, security), name);
  EXPECT_TRUE(node.ok()) << node.error().message;
  if (!node.ok()) return p;
  p.node = std::move(*node);
  auto w = p.node->open_writer(topic::kPrograms);
  EXPECT_TRUE(w.ok()) << w.error().message;
  if (w.ok()) p.programs = *w;
  return p;
}

// The rogue writes `p` once (reliable, transient local: a vehicle that matched
// it, even late, would get it, as the one-CA control shows) and the vehicle is
// watched for 3 s: any ack of the rogue's program ends the wait at once.
void rogue_tries(SecureVehicle& v, Writer<msg::Program>* w, const msg::Program& p) {
  ASSERT_TRUE(w->write(p).ok());
  const std::string id = p.program_id().to_string();
  const bool acked = v.wait([&](const VehicleView& view) {
    for (const auto* ids : {&view.completed, &view.aborted, &view.rejected}) {
      if (std::find(ids->begin(), ids->end(), id) != ids->end()) return true;
    }
    return false;
  }, 3s);
  EXPECT_FALSE(acked) << "the vehicle acked the rogue's " << id;
}

// What every rogue test asserts: the legitimate programs ran, the rogue's
// did not (its acks, the journal, the depth: 1 m per legitimate DOWN 1).
void expect_only_legit(SecureVehicle& v, const std::vector<std::string>& legit, const std::string& rogue) {
  // The status after the last program: 1 m per DOWN 1, no photo (a rogue's DOWN 7 would never settle there).
  const double depth = static_cast<double>(legit.size());
  EXPECT_TRUE(v.wait([&](const VehicleView& view) {
    return view.status && std::abs(view.status->depth() - depth) < 0.05 && view.status->mode() == msg::MODE_IDLE;
  }, 10s)) << "the vehicle did not settle at " << depth << " m";
  const VehicleView& view = v.view();
  EXPECT_EQ(view.completed, legit);
  EXPECT_TRUE(std::find(view.aborted.begin(), view.aborted.end(), rogue) == view.aborted.end());
  EXPECT_TRUE(std::find(view.rejected.begin(), view.rejected.end(), rogue) == view.rejected.end());
  EXPECT_EQ(v.journal().find(rogue), std::string::npos) << v.journal();
  EXPECT_EQ(v.log().find(rogue), std::string::npos);
  ASSERT_TRUE(view.status.has_value());
  EXPECT_NEAR(view.status->depth(), depth, 0.05);
  EXPECT_EQ(view.status->snapshots(), 0);  // the rogue's SNAPSHOT never ran
}

// The legitimate path before and after the rogue has had its go.
void run_rogue_case(int domain, const Deployment& d, const std::function<void(SecureVehicle&)>& rogue) {
  SecureVehicle v(d, domain);
  v.watch(*security_files(d.path(), "console"));
  ASSERT_TRUE(v.up()) << "the secure vehicle did not come up";
  Peer legit = peer(domain, *security_files(d.path(), "interpreter"), "security test interpreter");
  ASSERT_NE(legit.programs, nullptr);
  ASSERT_TRUE(legit.programs->write(program("interpreter/1", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/1")) << "the legitimate program did not run";
  rogue(v);
  ASSERT_TRUE(legit.programs->write(program("interpreter/2", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/2")) << "the legitimate program after the rogue did not run";
  expect_only_legit(v, {"interpreter/1", "interpreter/2"}, "rogue/1");
}

// ---- the material ------------------------------------------------------

TEST(SecurityMaterialTest, InitMakesTwoCasSignedDocumentsAndPrivateKeys) {
  Deployment d;
  for (const char* id : {"camera-1", "interpreter", "sim-1", "vehicle-1", "bluerov-1", "console", "record"}) {
    const std::string dir = d.file(std::string("identities/") + id);
    EXPECT_EQ(mode_of(dir + "/key.pem"), 0600) << id;
    EXPECT_EQ(mode_of(dir + "/cert.pem"), 0644) << id;
    // The identity is the Identity CA's, its permissions the Permissions CA's.
    EXPECT_EQ(sh("openssl verify -CAfile " + d.file("identity_ca/cert.pem") + " " + dir + "/cert.pem").code, 0) << id;
    EXPECT_NE(sh("openssl verify -CAfile " + d.file("permissions_ca/cert.pem") + " " + dir + "/cert.pem").code, 0);
    EXPECT_EQ(sh("openssl smime -verify -in " + dir + "/permissions.p7s -CAfile " + d.file("permissions_ca/cert.pem") +
                 " -out /dev/null").code, 0) << id;
  }
  for (const char* ca : {"identity_ca", "permissions_ca", "web_ca"}) {
    EXPECT_EQ(mode_of(d.file(std::string(ca) + "/key.pem")), 0600) << ca;
  }
  EXPECT_EQ(mode_of(d.file("web-token")), 0600);
  EXPECT_NE(read(d.file("identity_ca/cert.pem")), read(d.file("permissions_ca/cert.pem")));
  EXPECT_EQ(sh("openssl smime -verify -in " + d.file("governance.p7s") + " -CAfile " + d.file("permissions_ca/cert.pem") +
               " -out /dev/null").code, 0);
  EXPECT_NE(sh("openssl smime -verify -in " + d.file("governance.p7s") + " -CAfile " + d.file("identity_ca/cert.pem") +
               " -out /dev/null").code, 0);
  // The console may publish the ABORT topic and nothing else.
  const std::string console = read(d.file("identities/console/permissions.xml"));
  EXPECT_NE(console.find("<publish>\n          <topics>\n            <topic>vehicle/abort</topic>\n          </topics>"),
            std::string::npos) << console;
  EXPECT_EQ(console.find("<topic>vehicle/programs</topic>"), std::string::npos);
  // The recorder reads every topic and may publish none.
  const std::string recorder = read(d.file("identities/record/permissions.xml"));
  EXPECT_NE(recorder.find("<subscribe>\n          <topics>\n            <topic>*</topic>"), std::string::npos) << recorder;
  EXPECT_EQ(recorder.find("<publish>"), std::string::npos) << recorder;

  const Shell issued = sh(afeis("security issue " + d.path() + " --role vehicle --name bluerov-2"));
  EXPECT_EQ(issued.code, 0) << issued.out;
  EXPECT_EQ(read(d.file("identities/bluerov-2/role")), "vehicle\n");
  EXPECT_EQ(mode_of(d.file("identities/bluerov-2/key.pem")), 0600);
}

TEST(SecurityMaterialTest, BadRequestsAreRefusedNamingWhat) {
  Deployment d;
  TempDir other("sec-other");
  struct Case {
    std::string args, message;
  };
  const Shell own = sh(afeis("security init " + other.file("own")));
  ASSERT_EQ(own.code, 0) << own.out;
  // A CA certificate from another deployment beside this one's key.
  fs::copy_file(other.file("own/permissions_ca/cert.pem"), d.file("permissions_ca/cert.pem"),
                fs::copy_options::overwrite_existing);
  for (const Case& c : std::vector<Case>{
           {"security init " + other.file("own"), "holds CAs already: use 'afeis security issue"},
           {"security issue " + other.file("own") + " --role pilot --name x",
            "--role: 'pilot' is not one of: recognizer interpreter vehicle console recorder web"},
           {"security issue " + other.file("own") + " --role vehicle --name ../x", "--name: '../x': must start"},
           {"security issue " + other.file("own") + " --role vehicle --name sim-1", "sim-1: exists already"},
           {"security issue " + other.file("none") + " --role vehicle --name v", "no such directory"},
           {"security issue " + d.path() + " --role vehicle --name v",
            "permissions_ca: cert.pem and key.pem do not belong together"},
           {"security issue " + other.file("own") + " --role vehicle", "issue: needs --name"},
       }) {
    const Shell r = sh(afeis(c.args));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
  const Shell no_openssl = sh("OPENSSL=/nonexistent/openssl " + afeis("security init " + other.file("new")));
  EXPECT_EQ(no_openssl.code, 2);
  EXPECT_NE(no_openssl.out.find("the openssl command (/nonexistent/openssl) is missing"), std::string::npos)
      << no_openssl.out;
  EXPECT_FALSE(fs::exists(other.file("new")));
}

TEST(SecurityMaterialTest, AServiceNamesTheIdentityFileItCannotUse) {
  Deployment d;
  Shell r = sh(afeis("vehicle --adapter sim --id nobody --security " + d.path()));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no identity 'nobody'"), std::string::npos) << r.out;
  fs::remove(d.file("identities/sim-1/key.pem"));
  r = sh(afeis("vehicle --adapter sim --id sim-1 --security " + d.path()));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(d.file("identities/sim-1/key.pem") + " (the identity's private key): no such file"),
            std::string::npos) << r.out;
  r = sh(afeis("console --security " + d.file("missing")));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--security " + d.file("missing") + ": no such directory"), std::string::npos) << r.out;
}

// ---- rogues ------------------------------------------------------------

// (a) No certificate: a plain participant on the secure domain.
TEST(RogueTest, AParticipantWithoutACertificateGetsNoCommandRun) {
  Deployment d;
  run_rogue_case(60, d, [&](SecureVehicle& v) {
    Peer rogue = peer(60, std::nullopt, "rogue plain");
    ASSERT_NE(rogue.programs, nullptr);
    rogue_tries(v, rogue.programs, program("rogue/1", kRogue));
    EXPECT_EQ(rogue.programs->matched(), 0);
  });
}

// (b) A certificate and permissions of its own CAs (a deployment of its own).
TEST(RogueTest, AParticipantOfItsOwnCasGetsNoCommandRun) {
  Deployment d, own;
  run_rogue_case(61, d, [&](SecureVehicle& v) {
    Peer rogue = peer(61, *security_files(own.path(), "interpreter"), "rogue own ca");
    ASSERT_NE(rogue.programs, nullptr);
    rogue_tries(v, rogue.programs, program("rogue/1", kRogue));
    EXPECT_EQ(rogue.programs->matched(), 0);
  });
}

// (c) CVE-2023-24010: a real identity (certificate `id`/cert.pem of the
// Identity CA, key `id`/key.pem) signs its own permissions (everything,
// everywhere) and governance with its identity key; its local Permissions CA
// is the Identity CA `identity_ca`, so that its own participant believes them.
SecurityFiles self_signed(const std::string& id, const std::string& subject, const std::string& governance_xml,
                          const std::string& identity_ca, const TempDir& dir) {
  const std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<dds><permissions><grant name=\"intruder\">\n"
      "<subject_name>" + subject + "</subject_name>\n"
      "<validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>\n"
      "<allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>\n"
      "<publish><topics><topic>*</topic></topics></publish>\n"
      "<subscribe><topics><topic>*</topic></topics></subscribe></allow_rule>\n"
      "<default>DENY</default></grant></permissions></dds>\n";
  const std::string perms = dir.write("intruder.xml", xml);
  const std::string sign = "openssl smime -sign -text -signer " + id + "/cert.pem -inkey " + id + "/key.pem";
  EXPECT_EQ(sh(sign + " -in " + perms + " -out " + dir.file("intruder.p7s")).code, 0);
  EXPECT_EQ(sh(sign + " -in " + governance_xml + " -out " + dir.file("intruder-governance.p7s")).code, 0);
  SecurityFiles f;
  f.identity_ca = identity_ca;
  f.certificate = id + "/cert.pem";
  f.private_key = id + "/key.pem";
  f.permissions_ca = identity_ca;
  f.governance = dir.file("intruder-governance.p7s");
  f.permissions = dir.file("intruder.p7s");
  return f;
}

TEST(RogueTest, SelfSignedPermissionsOfARealIdentityGetNoCommandRunWithTwoCas) {
  Deployment d;
  TempDir work("sec-cve");
  const Shell issued = sh(afeis("security issue " + d.path() + " --role console --name intruder"));
  ASSERT_EQ(issued.code, 0) << issued.out;
  const SecurityFiles intruder = self_signed(d.file("identities/intruder"), "CN=intruder,OU=console,O=AFEIS",
                                             d.file("governance.xml"), d.file("identity_ca/cert.pem"), work);
  run_rogue_case(62, d, [&](SecureVehicle& v) {
    Peer rogue = peer(62, intruder, "rogue self-signed");
    ASSERT_NE(rogue.programs, nullptr) << "the rogue's own participant refused its permissions";
    rogue_tries(v, rogue.programs, program("rogue/1", kRogue));
    EXPECT_EQ(rogue.programs->matched(), 0);
  });
}

// The control: the same attack against a deployment whose one CA is both
// the Identity and the Permissions CA (made here with openssl, as a careless
// set-up would) runs the intruder's program. This is what the two CAs
// prevent, and it shows that the test above can fail.
TEST(RogueTest, SelfSignedPermissionsPassWhenOneCaIsBoth) {
  Deployment d;  // for its governance and sim-1's permissions document
  TempDir work("sec-cve");
  const std::string one = work.file("one");
  for (const char* sub : {"identity_ca", "permissions_ca", "identities/sim-1", "identities/intruder"}) {
    fs::create_directories(one + "/" + sub);
  }
  const std::string ca = one + "/identity_ca";
  ASSERT_EQ(sh("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -keyout " + ca +
               "/key.pem -out " + ca + "/cert.pem -days 30 -subj /O=AFEIS/CN=One-CA").code, 0);
  fs::copy_file(ca + "/cert.pem", one + "/permissions_ca/cert.pem");
  auto issue = [&](const std::string& name, const std::string& subj) {
    const std::string dir = one + "/identities/" + name;
    const Shell r = sh("openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -keyout " + dir +
                       "/key.pem -subj " + subj + " | openssl x509 -req -CA " + ca + "/cert.pem -CAkey " + ca +
                       "/key.pem -set_serial 0x" + std::to_string(name.size()) + "1 -days 30 -out " + dir + "/cert.pem");
    EXPECT_EQ(r.code, 0) << r.out;
  };
  issue("sim-1", "/O=AFEIS/OU=vehicle/CN=sim-1");
  issue("intruder", "/O=AFEIS/OU=console/CN=intruder");
  const std::string sign = "openssl smime -sign -text -signer " + ca + "/cert.pem -inkey " + ca + "/key.pem";
  ASSERT_EQ(sh(sign + " -in " + d.file("governance.xml") + " -out " + one + "/governance.p7s").code, 0);
  ASSERT_EQ(sh(sign + " -in " + d.file("identities/sim-1/permissions.xml") + " -out " + one +
               "/identities/sim-1/permissions.p7s").code, 0);
  const SecurityFiles intruder = self_signed(one + "/identities/intruder", "CN=intruder,OU=console,O=AFEIS",
                                             d.file("governance.xml"), ca + "/cert.pem", work);

  SecureVehicle v(d, 63, one);
  // The intruder watches with its own participant: it may read everything now.
  v.watch(intruder);
  ASSERT_TRUE(v.up()) << "the one-CA vehicle did not come up (or the intruder was refused)";
  Peer rogue = peer(63, intruder, "rogue self-signed");
  ASSERT_NE(rogue.programs, nullptr);
  ASSERT_TRUE(rogue.programs->write(program("rogue/1", kDown1)).ok());
  EXPECT_TRUE(v.completed("rogue/1")) << "with one CA the self-signed permissions were refused after all";
  EXPECT_NE(v.journal().find("rogue/1"), std::string::npos);
}

// (d) A real console identity: its permissions grant vehicle/abort only.
TEST(RogueTest, AConsoleIdentityCannotSendAProgramButItsAbortArrives) {
  Deployment d;
  run_rogue_case(64, d, [&](SecureVehicle&) {
    auto node = Node::create(options(64, *security_files(d.path(), "console")), "rogue console");
    ASSERT_TRUE(node.ok()) << node.error().message;
    auto w = (*node)->open_writer(topic::kPrograms);
    ASSERT_FALSE(w.ok()) << "Fast DDS let a console identity write vehicle/programs";
    EXPECT_NE(w.error().message.find("cannot create a DDS writer on vehicle/programs"), std::string::npos)
        << w.error().message;
  });
  // The console's own path: its ABORT on vehicle/abort stops the vehicle.
  SecureVehicle v(d, 65);
  v.watch(*security_files(d.path(), "console"));
  ASSERT_TRUE(v.up());
  auto node = Node::create(options(65, *security_files(d.path(), "console")), "console abort");
  ASSERT_TRUE(node.ok());
  auto abort = (*node)->open_writer(topic::kAbort);
  ASSERT_TRUE(abort.ok()) << abort.error().message;
  // The vehicle's reader and the watching console's.
  ASSERT_TRUE(eventually([&] { return (*abort)->matched() >= 2; }, 20s));
  ASSERT_TRUE((*abort)->write(program("console/1", {}, true)).ok());
  EXPECT_TRUE(v.completed("console/1"));
  EXPECT_TRUE(v.wait([](const VehicleView& view) { return view.status && view.status->mode() == msg::MODE_HOLDING; },
                     5s));
}

// ---- replay ------------------------------------------------------------

// The vehicle's QoS profile for the wire tests: deploy/afeis-profiles.xml,
// whose only transport is UDP (no shared memory), so that everything that
// reaches the vehicle goes as UDP datagrams over lo, where UdpCapture sees it.
std::string udp_only_profiles(const TempDir& dir) {
  std::string xml = read(kProfiles);
  const auto from = xml.find("<userTransports>");
  const auto to = xml.find("</userTransports>", from);
  EXPECT_TRUE(from != std::string::npos && to != std::string::npos) << kProfiles << ": no <userTransports>";
  if (from != std::string::npos && to != std::string::npos) {
    EXPECT_EQ(xml.substr(from, to - from).find("afeis.shm"), std::string::npos)
        << kProfiles << ": shared memory is among userTransports";
  }
  // And a fixed participant id: the vehicle restarted after a kill -9 then
  // listens on the ports of the one it replaced, as before the services took
  // a new id per process (docs/dds.md), so that a replay to those ports
  // reaches it (as one to its new ports would).
  const std::string rtps = "<participant profile_name=\"afeis.participant\" is_default_profile=\"true\">\n      <rtps>\n";
  const auto p = xml.find(rtps);
  EXPECT_NE(p, std::string::npos) << kProfiles << ": the participant profile's <rtps> moved";
  if (p != std::string::npos) xml.insert(p + rtps.size(), "        <participantID>0</participantID>\n");
  return dir.write("udp-profiles.xml", xml);
}

// RTPS on the wire (RTPS 2.x, section 9.4): a 20-byte header ("RTPS",
// version, vendor, the sending participant's GUID prefix), then submessages:
// an id, flags (bit 0: little endian), a 16-bit length, the body.
constexpr unsigned char kDataSubmessage = 0x15, kSecBody = 0x30, kPad = 0x01, kInfoTs = 0x09;

std::string prefix_of(const Peer& p) {
  const auto& prefix = p.programs->raw()->guid().guidPrefix;
  return std::string(reinterpret_cast<const char*>(prefix.value), sizeof prefix.value);
}

// Each submessage of `m`: its id and where its body starts.
std::vector<std::pair<unsigned char, std::size_t>> submessages(const std::string& m) {
  std::vector<std::pair<unsigned char, std::size_t>> out;
  for (std::size_t at = 20; at + 4 <= m.size();) {
    const auto id = static_cast<unsigned char>(m[at]);
    const auto b2 = static_cast<unsigned char>(m[at + 2]), b3 = static_cast<unsigned char>(m[at + 3]);
    const std::size_t length = (m[at + 1] & 1) != 0 ? (b2 | b3 << 8) : (b3 | b2 << 8);
    out.emplace_back(id, at + 4);
    if (length == 0 && id != kPad && id != kInfoTs) break;  // the last one: to the end
    at += 4 + length;
  }
  return out;
}

// What participant `from` (a GUID prefix) sent to process `pid`'s unicast
// ports on `domain` (the multicast ports are every participant's on this
// host), in `captured`.
std::vector<testing::Datagram> sent_to(const std::vector<testing::Datagram>& captured, const std::string& from,
                                       pid_t pid, int domain) {
  const std::set<int> ports = testing::udp_ports_of(pid);
  std::vector<testing::Datagram> out;
  for (const auto& d : captured) {
    if (testing::rtps_unicast(d.port, domain) && ports.count(d.port) > 0 && d.payload.size() >= 20 && d.payload.compare(0, 4, "RTPS") == 0 &&
        d.payload.compare(8, 12, from) == 0) {
      out.push_back(d);
    }
  }
  return out;
}

// Whether process `pid` has every port `datagrams` went to: a replay to them reaches it.
bool listens_at(pid_t pid, const std::vector<testing::Datagram>& datagrams) {
  const std::set<int> ports = testing::udp_ports_of(pid);
  return std::all_of(datagrams.begin(), datagrams.end(), [&](const auto& d) { return ports.count(d.port) > 0; });
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// A program runs once, whatever comes again. The vehicle has no shared
// memory (udp_only_profiles, as shipped), so that what the legitimate interpreter's
// participant sends it while its program goes (handshake, discovery, the
// program, heartbeats) is captured on lo; it is then sent again byte for
// byte to the same addresses and ports: (a) to the vehicle that ran it; (b)
// to the vehicle killed -9 and restarted (a new participant, the same
// identity; the writer is still there, and durability delivers its last
// program again); (c) after the interpreter's participant is replaced by a new one
// of the same identity, which also writes the program again (the same
// sample, a fresh stamp). After each, a legitimate program runs (the
// datagrams before it have been read by then), and in the end the
// program's one command has run once (the vehicle's log), its journal
// lines are the first run's, and the vehicle is at the depth of the
// legitimate programs since the restart. docs/security.md "Replay" says
// which layer stops which.
TEST(ReplayTest, ACapturedProgramSentAgainOnTheWireRunsOnce) {
  Deployment d;
  TempDir dir("sec-replay");
  constexpr int kDomain = 66;
  SecureVehicle v(kDomain, d.path(), udp_only_profiles(dir));
  v.watch(*security_files(d.path(), "console"));
  ASSERT_TRUE(v.up());
  const auto interpreter = *security_files(d.path(), "interpreter");
  const int base = testing::rtps_port_base(kDomain);
  testing::UdpCapture capture(base, base + 249);
  ASSERT_EQ(capture.error(), "");
  auto first = std::make_unique<Peer>(peer(kDomain, interpreter, "interpreter run 1"));
  ASSERT_NE(first->programs, nullptr);
  const msg::Program captured = program("interpreter/1", kDown1);
  ASSERT_TRUE(first->programs->write(captured).ok());
  ASSERT_TRUE(v.completed("interpreter/1"));
  const auto pid = v.launcher().pid("vehicle");
  ASSERT_TRUE(pid.has_value());
  const std::vector<testing::Datagram> wire = sent_to(capture.stop(), prefix_of(*first), *pid, kDomain);
  EXPECT_EQ(capture.dropped(), 0u);
  EXPECT_EQ(capture.fragments(), 0);
  // Encrypted: the program's id is nowhere on the wire, but its writer's
  // submessages to the vehicle's user-data port are, sealed.
  ASSERT_FALSE(wire.empty()) << "nothing captured from the interpreter to the vehicle";
  std::size_t sealed = 0;
  for (const auto& dg : wire) {
    EXPECT_EQ(dg.payload.find("interpreter/1"), std::string::npos) << "the program id in the clear, to port " << dg.port;
    const auto subs = submessages(dg.payload);
    if (testing::rtps_user_unicast(dg.port, kDomain) &&
        std::any_of(subs.begin(), subs.end(), [](const auto& s) { return s.first == kSecBody; })) {
      ++sealed;
    }
  }
  EXPECT_GT(sealed, 0u) << "no encrypted submessage to the vehicle's user-data port among " << wire.size();
  const std::string journal = v.journal();
  std::cerr << "captured " << wire.size() << " datagrams from the interpreter to the vehicle, " << sealed
            << " with encrypted user data\n";

  // (a) The vehicle that ran it.
  ASSERT_EQ(testing::replay(wire), "");
  ASSERT_TRUE(first->programs->write(program("interpreter/2", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/2"));
  // Not even handed to the vehicle service (which would log that it ran it
  // already): the reader had those sequence numbers of that writer.
  EXPECT_EQ(v.log().find("program interpreter/1 has been run already"), std::string::npos) << v.log();

  // (b) The vehicle dies and comes back: durability delivers the writer's
  // last sample, interpreter/2, again (the journal refuses it).
  ASSERT_TRUE(v.launcher().kill("vehicle", SIGKILL).ok());
  ASSERT_TRUE(eventually([&] { return v.launcher().starts("vehicle") == 2 && v.launcher().running("vehicle"); }, 20s));
  ASSERT_TRUE(eventually([&] { return v.log().find("program interpreter/2 has been run already; not again") !=
                                      std::string::npos; }, 30s)) << "durability did not deliver it again";
  // The console hears the restarted vehicle (at the surface again) before its acks matter: they are volatile.
  ASSERT_TRUE(v.wait([](const VehicleView& view) {
    return view.alive && view.status && std::abs(view.status->depth()) < 0.05;
  }, 30s));
  const auto restarted_pid = v.launcher().pid("vehicle");
  ASSERT_TRUE(restarted_pid.has_value());
  const pid_t restarted = *restarted_pid;
  ASSERT_TRUE(listens_at(restarted, wire)) << "the restarted vehicle has other ports: the replay would not reach it";
  ASSERT_EQ(testing::replay(wire), "");
  ASSERT_TRUE(first->programs->write(program("interpreter/3", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/3"));
  EXPECT_EQ(v.log().find("program interpreter/1 has been run already"), std::string::npos) << v.log();

  // (c) The interpreter restarts: a new participant of the same identity;
  // the old participant's datagrams come, then the new one writes the
  // program again.
  first.reset();
  Peer second = peer(kDomain, interpreter, "interpreter run 2");
  ASSERT_NE(second.programs, nullptr);
  ASSERT_TRUE(eventually([&] { return second.programs->matched() >= 2; }, 20s));  // the vehicle and the console
  ASSERT_TRUE(listens_at(restarted, wire));
  ASSERT_EQ(testing::replay(wire), "");
  ASSERT_TRUE(second.programs->write(program("interpreter/4", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/4"));
  EXPECT_EQ(v.log().find("program interpreter/1 has been run already"), std::string::npos) << v.log();
  msg::Program again = captured;
  again.stamp_ns(now_ns());  // fresh: not refused as stale, only as run already
  ASSERT_TRUE(second.programs->write(again).ok());
  // New sequence numbers of a new writer, decoded with its keys: only the journal stops it.
  EXPECT_TRUE(eventually([&] { return v.log().find("program interpreter/1 has been run already; not again") !=
                                      std::string::npos; }, 20s)) << v.log();

  // 0 commands more: interpreter/1's one command ran once, its journal lines
  // are the first run's, and the restarted vehicle (at the surface again) ran
  // interpreter/3 and /4 only.
  EXPECT_EQ(count(v.log(), "interpreter/1: command "), 1u) << v.log();
  EXPECT_EQ(count(v.journal(), "interpreter/1"), count(journal, "interpreter/1")) << v.journal();
  const auto& completed = v.view().completed;
  EXPECT_EQ(std::count(completed.begin(), completed.end(), "interpreter/1"), 1);
  EXPECT_TRUE(v.wait([](const VehicleView& view) {
    return view.status && std::abs(view.status->depth() - 2.0) < 0.05 && view.status->mode() == msg::MODE_IDLE;
  }, 10s));
  ASSERT_TRUE(v.view().status.has_value());
  EXPECT_EQ(v.view().status->snapshots(), 0);
}

// The control: the same capture without security holds the program itself,
// its id in the clear in a DATA submessage of its writer to the vehicle's
// user-data port. So the capture above is the real traffic, and that the id
// is not in it is the encryption's doing.
TEST(ReplayTest, WithoutSecurityTheCaptureHoldsTheProgramInTheClear) {
  TempDir dir("sec-plain");
  constexpr int kDomain = 68;
  SecureVehicle v(kDomain, std::nullopt, udp_only_profiles(dir));
  v.watch(std::nullopt);
  ASSERT_TRUE(v.up());
  const int base = testing::rtps_port_base(kDomain);
  testing::UdpCapture capture(base, base + 249);
  ASSERT_EQ(capture.error(), "");
  Peer plain = peer(kDomain, std::nullopt, "plain interpreter");
  ASSERT_NE(plain.programs, nullptr);
  ASSERT_TRUE(plain.programs->write(program("interpreter/1", kDown1)).ok());
  ASSERT_TRUE(v.completed("interpreter/1"));
  const auto pid = v.launcher().pid("vehicle");
  ASSERT_TRUE(pid.has_value());
  const auto wire = sent_to(capture.stop(), prefix_of(plain), *pid, kDomain);
  const auto& writer = plain.programs->raw()->guid().entityId.value;
  std::size_t found = 0;
  for (const auto& dg : wire) {
    for (const auto& [id, body] : submessages(dg.payload)) {
      // DATA: extra flags (2), octets to inline QoS (2), reader id (4), writer id (4), ...
      if (id == kDataSubmessage && testing::rtps_user_unicast(dg.port, kDomain) && body + 12 <= dg.payload.size() &&
          dg.payload.compare(body + 8, 4, reinterpret_cast<const char*>(writer), 4) == 0 &&
          dg.payload.find("interpreter/1", body) != std::string::npos) {
        ++found;
      }
    }
  }
  EXPECT_GT(found, 0u) << "no DATA of the programs writer with the program's id among " << wire.size()
                       << " datagrams to the vehicle";
}

// ---- the whole system --------------------------------------------------

// The synthetic diver signs task 1 (DOWN 1; SNAPSHOT) in front of the real
// recognizer; every service and the demo's own view are secure.
TEST(SecureSystemTest, TheDiversProgramRunsEndToEndWithSecurity) {
  Deployment d;
  TempDir out("sec-demo");
  const Shell r = sh(afeis("demo --headless --domain 67 --security " + d.path() + " --script " + kRoot +
                         "/recognition/synth/scripts/task1_down_photo.script --keymaps " + kRoot +
                         "/keymaps/field --timeout 90 --report " + out.file("report.json") + " --record " +
                         out.file("dive.mcap")));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("(secure: " + d.path() + ")"), std::string::npos) << r.out;
  const std::string report = read(out.file("report.json"));
  EXPECT_NE(report.find("\"ok\":true"), std::string::npos) << report;
  EXPECT_NE(report.find("\"executed\":[{\"name\":\"DOWN\",\"args\":[1]},{\"name\":\"SNAPSHOT\",\"args\":[]}]"),
            std::string::npos) << report;
  // The recorder (its own identity, the recorder role) read the encrypted topics too.
  const Shell info = sh(afeis("record info " + out.file("dive.mcap")));
  EXPECT_EQ(info.code, 0) << info.out;
  EXPECT_NE(info.out.find("programs sent: 1\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find(": DOWN 1; SNAPSHOT\n"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("  vehicle/acks "), std::string::npos) << info.out;
}

// ---- the web console ---------------------------------------------------

std::string token_of(const Deployment& d) {
  std::string t = read(d.file("web-token"));
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  return t;
}

TEST(SecureWebConsoleTest, AbortNeedsTheTokenOverHttpsWithTheIssuedCertificate) {
  Deployment d;
  int aborts = 0;
  WebServerOptions o;
  o.address = HttpAddress{"127.0.0.1", 0};
  o.abort = [&]() -> Result<std::string> {
    ++aborts;
    return std::string("console/1");
  };
  o.token = token_of(d);
  o.tls_cert = d.file("web/127.0.0.1/cert.pem");
  o.tls_key = d.file("web/127.0.0.1/key.pem");
  auto server = WebServer::start(o);
  ASSERT_TRUE(server.ok()) << server.error().message;
  const int port = (*server)->port();

  httplib::SSLClient c("127.0.0.1", port);
  c.set_ca_cert_path(d.file("web_ca/cert.pem").c_str());
  c.enable_server_certificate_verification(true);
  auto page = c.Get("/");
  ASSERT_TRUE(page) << httplib::to_string(page.error());
  EXPECT_EQ(page->status, 200);
  httplib::Headers confirm = {{"X-AFEIS-Confirm", "ABORT"}};
  auto none = c.Post("/api/abort", confirm, "", "text/plain");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(none->body.find("X-AFEIS-Token"), std::string::npos);
  std::string wrong = o.token;
  wrong.back() = wrong.back() == 'a' ? 'b' : 'a';
  for (const std::string& t : {wrong, o.token.substr(0, o.token.size() - 1), o.token + "0", std::string()}) {
    httplib::Headers h = confirm;
    h.emplace("X-AFEIS-Token", t);
    auto r = c.Post("/api/abort", h, "", "text/plain");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << "token '" << t << "'";
  }
  EXPECT_EQ(aborts, 0);
  httplib::Headers right = confirm;
  right.emplace("X-AFEIS-Token", o.token);
  auto ok = c.Post("/api/abort", right, "", "text/plain");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(ok->body, "{\"program_id\":\"console/1\"}");
  EXPECT_EQ(aborts, 1);

  // Plain HTTP gets no page; a client that trusts another CA refuses the server.
  httplib::Client plain("127.0.0.1", port);
  plain.set_connection_timeout(2);
  plain.set_read_timeout(2);
  auto p = plain.Get("/");
  EXPECT_TRUE(!p || p->status != 200);
  httplib::SSLClient stranger("127.0.0.1", port);
  stranger.set_ca_cert_path(d.file("identity_ca/cert.pem").c_str());
  stranger.enable_server_certificate_verification(true);
  EXPECT_FALSE(stranger.Get("/"));
}

TEST(SecureWebConsoleTest, BadTokenFilesAndTlsDirectoriesAreUsageErrors) {
  Deployment d;
  TempDir dir("sec-web");
  const std::string shorty = dir.write("short", "abc\n");
  const std::string base = "console --http 127.0.0.1:0 --allow-abort --duration 1 ";
  Shell r = sh(afeis(base + "--token-file " + shorty));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--token-file " + shorty + ": the token must be one line of at least 16 characters"),
            std::string::npos) << r.out;
  r = sh(afeis(base + "--token-file " + dir.file("missing")));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(dir.file("missing")), std::string::npos) << r.out;
  r = sh(afeis(base + "--tls " + dir.path()));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--tls " + dir.path() + ": no cert.pem"), std::string::npos) << r.out;
  r = sh(afeis("console --token-file " + d.file("web-token")));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--token-file: only with --allow-abort"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace afeis::services
