// The web console without DDS: the snapshot a ConsoleCore renders as JSON,
// and the HTTP server on a free port of 127.0.0.1 read by a real client
// (the page, gesture pictures, the event stream, the ABORT endpoint).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "console_core.hpp"
#include "convert.hpp"
#include "eventually.hpp"
#include "web_server.hpp"
#include "web_state.hpp"

#include <httplib.h>

namespace afeis::services {
namespace {

using namespace std::chrono_literals;

msg::VehicleStatus status(const std::string& id, std::int64_t stamp_ns, double depth) {
  msg::VehicleStatus s;
  s.vehicle_id(id);
  s.stamp_ns(stamp_ns);
  s.depth(depth);
  s.x(depth / 2);
  s.mode(msg::MODE_EXECUTING);
  s.program_id("i/1");
  s.command_index(0);
  s.command_name("DOWN");
  s.battery(0.5f);
  return s;
}

TEST(WebAddressTest, TakesAddrPortOrAPortAndNamesTheFlagOtherwise) {
  auto a = parse_http_address("0.0.0.0:9000", "--http");
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->host, "0.0.0.0");
  EXPECT_EQ(a->port, 9000);
  auto p = parse_http_address("8081", "--http");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->host, "127.0.0.1");
  EXPECT_EQ(p->port, 8081);
  for (const char* bad : {"", "host:", ":80", "127.0.0.1:65536", "127.0.0.1:http", "127.0.0.1:-1"}) {
    auto r = parse_http_address(bad, "--web");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().message.rfind("--web: \"" + std::string(bad) + "\"", 0), 0u) << r.error().message;
  }
}

TEST(WebStateTest, Base64IsRfc4648) {
  auto b64 = [](const std::string& s) { return base64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const std::uint8_t high[] = {0xff, 0xfe, 0x00};
  EXPECT_EQ(base64(high, 3), "//4A");
}

TEST(WebStateTest, TheSnapshotHasTheStatementWithMeaningsTheVehicleAndItsTrackProgramsAndAlerts) {
  ConsoleCore c;
  msg::KeymapSet k;
  k.interpreter_id("interp");
  msg::KeymapTable t;
  t.slot(0);
  t.name("0.ini");
  msg::KeymapEntry e;
  e.gesture("A");
  e.meaning("BEGIN");
  t.entries().push_back(e);
  e.gesture("D");
  e.meaning("DOWN");
  t.entries().push_back(e);
  k.keymaps().push_back(t);
  c.on_keymaps(k);
  msg::InterpreterState st;
  st.interpreter_id("interp");
  st.pending().push_back("A");
  st.pending().push_back("D");
  st.expected_kinds().push_back("digit");
  st.expected_gestures().push_back("Z");
  st.active_keymap(0);
  st.last_error("a \"quoted\" error");
  st.last_error_index(4);
  c.on_state(st);
  const std::int64_t t0 = 1'000'000'000'000;
  for (int i = 0; i < 5; ++i) c.on_status(status("sim-1", t0 + i * 500'000'000LL, 0.25 * i));
  c.on_status(status("sim-1", t0 + 5 * 500'000'000LL - 1, 9.0));  // under 0.5 s after the last point: not a point
  msg::Program p;
  p.program_id("i/1");
  p.vehicle_id("*");
  p.interpreter_id("i");
  to_msg(interpreter::Program{{"DOWN", {interpreter::Value::of(1)}}}, &p.commands());
  c.on_program(p);
  msg::ProgramAck a;
  a.vehicle_id("sim-1");
  a.program_id("i/1");
  a.kind(msg::ACK_REJECTED);
  a.reason("no DOWN");
  c.on_ack(a);
  c.on_liveliness("sim-1", false);

  WebStateInfo info;
  info.start_ns = t0;
  info.version = 7;
  const std::string j = web_state_json(c, info);
  auto has = [&](const std::string& s) { return j.find(s) != std::string::npos; };
  EXPECT_TRUE(has("\"version\":7")) << j;
  EXPECT_TRUE(has("\"pending\":[{\"gesture\":\"A\",\"meaning\":\"BEGIN\"},{\"gesture\":\"D\",\"meaning\":\"DOWN\"}]")) << j;
  EXPECT_TRUE(has("\"expected\":[{\"gesture\":\"Z\",\"meaning\":\"\"}]")) << j;  // not in the keymap
  EXPECT_TRUE(has("\"keymap\":{\"slot\":0,\"name\":\"0.ini\"")) << j;
  EXPECT_TRUE(has("\"last_error\":\"a \\\"quoted\\\" error\",\"last_error_index\":4")) << j;
  EXPECT_TRUE(has("\"id\":\"sim-1\",\"kind\":\"\",\"alive\":false")) << j;
  EXPECT_TRUE(has("\"mode\":\"EXECUTING\",\"depth\":9,")) << j;  // the last status
  EXPECT_TRUE(has("\"history\":[[0,0,0,0],[0.5,0.25,0.125,0],[1,0.5,0.25,0],[1.5,0.75,0.375,0],[2,1,0.5,0]]")) << j;
  EXPECT_TRUE(has("\"commands\":[\"DOWN 1\"]")) << j;
  EXPECT_TRUE(has("\"outcome\":{\"sim-1\":\"REJECTED\"}")) << j;
  EXPECT_TRUE(has("\"reason\":\"no DOWN\"")) << j;
  // Newest first: the loss, the refusal, the interpreter's error.
  const auto lost = j.find("vehicle sim-1 lost"), refused = j.find("vehicle sim-1 refused i/1: no DOWN"),
             error = j.find("interpreter interp: a \\\"quoted\\\" error (signal 4)");
  ASSERT_NE(lost, std::string::npos) << j;
  ASSERT_NE(refused, std::string::npos) << j;
  ASSERT_NE(error, std::string::npos) << j;
  EXPECT_LT(lost, refused);
  EXPECT_LT(refused, error);
}

TEST(WebStateTest, AFaultAndAnAbortAreAlarmsOnceEachAndABackVehicleAWarning) {
  ConsoleCore c;
  const std::int64_t t0 = 1'000'000'000'000;
  msg::VehicleStatus s = status("sim-1", t0, 1.0);
  s.faults().push_back("autopilot heartbeat lost");
  c.on_status(s);
  s.stamp_ns(t0 + 200'000'000);
  c.on_status(s);  // the same fault again: no second alert
  msg::Program abort;
  abort.program_id("console/5");
  abort.vehicle_id("*");
  abort.interpreter_id("console");
  abort.kind(msg::PROGRAM_ABORT);
  c.on_program(abort);
  c.on_writer_removed("sim-1");
  c.on_status(status("sim-1", t0 + 400'000'000, 1.0));
  std::vector<std::string> texts;
  for (const auto& a : c.alerts()) texts.push_back(std::string(a.alarm ? "alarm: " : "warn: ") + a.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"alarm: vehicle sim-1 fault: autopilot heartbeat lost",
                                             "alarm: ABORT console/5 sent to every vehicle",
                                             "alarm: vehicle sim-1 lost (its service left)",
                                             "warn: vehicle sim-1 is back"}));
  EXPECT_EQ(c.vehicles().at("sim-1").lost_ns, 0);
}

TEST(WebStateTest, ALongDiveKeepsItsWholeTrackAtHalfTheResolution) {
  ConsoleCore c;
  const std::int64_t t0 = 1'000'000'000'000;
  for (int i = 0; i < 1000; ++i) c.on_status(status("v", t0 + i * 500'000'000LL, i));
  const auto& track = c.vehicles().at("v").track;
  ASSERT_LE(track.size(), VehicleView::kMaxTrack);
  EXPECT_GE(track.size(), VehicleView::kMaxTrack / 2);
  EXPECT_EQ(track.front().depth, 0);
  EXPECT_GE(track.back().depth, 998);  // the newest is kept
}

// A server on a free port, and a client of it.
class WebServerTest : public ::testing::Test {
 protected:
  void start(std::function<Result<std::string>()> abort, int max_streams = 4) {
    WebServerOptions o;
    o.address.port = 0;
    o.abort = std::move(abort);
    o.max_streams = max_streams;
    auto s = WebServer::start(std::move(o));
    ASSERT_TRUE(s.ok()) << s.error().message;
    server_ = std::move(*s);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(5, 0);
  }
  std::unique_ptr<WebServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(WebServerTest, ServesThePageItsFilesAndTheGesturePictures) {
  start(nullptr);
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<html"), std::string::npos);
  for (const char* f : {"/app.js", "/style.css"}) {
    auto r = client_->Get(f);
    ASSERT_TRUE(r) << f;
    EXPECT_EQ(r->status, 200) << f;
    EXPECT_FALSE(r->body.empty()) << f;
  }
  EXPECT_EQ(client_->Get("/nothing.js")->status, 404);
  auto png = client_->Get("/gesture/A.png");
  ASSERT_TRUE(png);
  ASSERT_EQ(png->status, 200);
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  const cv::Mat image = cv::imdecode(std::vector<std::uint8_t>(png->body.begin(), png->body.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(image.cols, 96);
  EXPECT_EQ(image.rows, 96);
  EXPECT_EQ(client_->Get("/gesture/NO_SUCH.png")->status, 404);
}

TEST_F(WebServerTest, AStreamGetsTheNewestStateAtOnceThenEachNewOneAndTheApiTheSame) {
  start(nullptr);
  server_->publish_state("{\"version\":1}");
  server_->publish_state("{\"version\":2}");  // the first is never sent: only the newest counts
  server_->publish_preview("cam", "{\"camera\":\"cam\",\"seq\":5}");
  EXPECT_EQ(client_->Get("/api/state")->body, "{\"version\":2}");

  std::string got;  // the reader's; read here after the join
  std::atomic<bool> saw_second{false}, saw_third{false};
  std::thread reader([&] {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(5, 0);
    // The browser's header: the stream must come uncompressed anyway.
    c.Get("/events", {{"Accept-Encoding", "gzip, deflate, br"}}, [&](const char* data, std::size_t n) {
      got.append(data, n);
      if (got.find("{\"version\":2}") != std::string::npos) saw_second = true;
      if (got.find("{\"version\":3}") != std::string::npos) {
        saw_third = true;
        return false;
      }
      return true;
    });
  });
  // Once the stream has given the newest state, publish the next.
  const bool opened = afeis::testing::eventually([&] { return saw_second.load(); }, 5000ms);
  EXPECT_EQ(server_->streams(), 1);
  server_->publish_state("{\"version\":3}");
  reader.join();
  ASSERT_TRUE(opened) << got;
  EXPECT_TRUE(saw_third) << got;
  EXPECT_EQ(got.find("version\":1}"), std::string::npos) << got;
  const auto first = got.find("event: state\ndata: {\"version\":2}\n\n");
  const auto preview = got.find("event: preview\ndata: {\"camera\":\"cam\",\"seq\":5}\n\n");
  const auto third = got.find("event: state\ndata: {\"version\":3}\n\n");
  ASSERT_NE(first, std::string::npos) << got;
  ASSERT_NE(preview, std::string::npos) << got;
  ASSERT_NE(third, std::string::npos) << got;
  EXPECT_LT(first, third);
  // The stream is counted until the server sees it closed (at its next keep-alive, 2 s).
  EXPECT_TRUE(afeis::testing::eventually([&] { return server_->streams() == 0; }, 5000ms)) << server_->streams();
}

TEST_F(WebServerTest, StreamsBeyondTheLimitGet503) {
  start(nullptr, 1);
  std::atomic<bool> stop{false};
  std::thread first([&] {
    httplib::Client c("127.0.0.1", server_->port());
    c.Get("/events", [&](const char*, std::size_t) { return !stop.load(); });
  });
  ASSERT_TRUE(afeis::testing::eventually([&] { return server_->streams() == 1; }, 2000ms));
  auto second = client_->Get("/events");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 503);
  stop = true;
  server_->publish_state("{}");  // wakes the first stream, which then sees its reader gone
  first.join();
}

TEST_F(WebServerTest, AbortNeedsTheConfirmationHeaderAndTheFlag) {
  int aborts = 0;
  start([&]() -> Result<std::string> {
    ++aborts;
    return std::string("console/123");
  });
  auto no_header = client_->Post("/api/abort", "", "application/json");
  ASSERT_TRUE(no_header);
  EXPECT_EQ(no_header->status, 400);
  EXPECT_EQ(aborts, 0);
  EXPECT_EQ(client_->Get("/api/abort")->status, 404);  // never by a link
  auto ok = client_->Post("/api/abort", {{"X-AFEIS-Confirm", "ABORT"}}, "", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(ok->body, "{\"program_id\":\"console/123\"}");
  EXPECT_EQ(aborts, 1);

  server_.reset();
  start(nullptr);  // without --allow-abort
  auto refused = client_->Post("/api/abort", {{"X-AFEIS-Confirm", "ABORT"}}, "", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
  EXPECT_NE(refused->body.find("--allow-abort"), std::string::npos);
}

TEST_F(WebServerTest, APortInUseIsAnErrorNamingTheAddress) {
  start(nullptr);
  WebServerOptions o;
  o.address.port = server_->port();
  auto second = WebServer::start(std::move(o));
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("127.0.0.1:" + std::to_string(server_->port())), std::string::npos)
      << second.error().message;
}

}  // namespace
}  // namespace afeis::services
