// What recording costs (docs/recording.md), in one run:
//   throughput  Google Benchmark: the recorder's work per sample (the sample
//               serialized to CDR as the wire carries it, then written into
//               the MCAP writer, chunks compressed and written to a file) for
//               a gesture frame (~130 B) and a camera preview (~20 kB), each
//               compression; messages/s and MB/s of CDR.
//   demo CPU    with --demo N: `afeis demo` run N times without and N times
//               with a real `afeis record` on its domain, alternating; the
//               CPU seconds of the demo's process tree (its services: the
//               recognizer at 30 fps, the interpreter, the vehicle) and of
//               the recorder, from wait4's rusage, and their ratio.
//
//   build/bench/recording_bench [benchmark flags]
//   build/bench/recording_bench --demo 2 [--domain 47]
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "afeis/recording/mcap.hpp"
#include "topic_io.hpp"

extern char** environ;

namespace {

namespace rec = afeis::recording;
namespace svc = afeis::services;
namespace fs = std::filesystem;

afeis::msg::GestureFrame frame(std::uint64_t seq) {
  afeis::msg::GestureFrame f;
  f.source_id("camera-1");
  f.seq(seq);
  f.stamp_ns(1765000000000000000 + static_cast<std::int64_t>(seq) * 33333333);
  f.class_index(static_cast<std::int16_t>(seq % 50));
  f.confidence(0.93f);
  for (int i = 0; i < 5; ++i) {
    afeis::msg::ClassProbability p;
    p.class_index(static_cast<std::int16_t>((seq + i) % 50));
    p.probability(0.9f / static_cast<float>(i + 1));
    f.top().push_back(p);
  }
  f.hand().x(200);
  f.hand().y(120);
  f.hand().width(160);
  f.hand().height(180);
  f.width(640);
  f.height(480);
  f.handedness("right");
  return f;
}

afeis::msg::CameraPreview preview(std::uint64_t seq) {
  afeis::msg::CameraPreview p;
  p.source_id("camera-1");
  p.seq(seq);
  p.width(320);
  p.height(240);
  std::vector<std::uint8_t> jpeg(20000);
  std::uint32_t x = static_cast<std::uint32_t>(seq) * 2654435761u;
  for (auto& b : jpeg) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);  // JPEG-like: incompressible
  p.jpeg(jpeg);
  return p;
}

template <typename P, typename Make>
void write_bench(benchmark::State& state, Make make) {
  const auto compression = static_cast<rec::Compression>(state.range(0));
  const std::string path = (fs::temp_directory_path() / ("afeis_recording_bench_" + std::to_string(getpid()) + ".mcap")).string();
  auto sink = rec::open_file_sink(path);
  rec::WriterOptions o;
  o.compression = compression;
  auto writer = rec::McapWriter::open(std::move(*sink), o);
  auto schema = (*writer)->add_schema(P().getName(), "omgidl", "");
  auto channel = (*writer)->add_channel(*schema, "bench", "cdr", {});
  std::uint64_t seq = 0, bytes = 0;
  // Samples that differ as a camera's do (a chunk of one sample repeated
  // compresses to nothing).
  std::vector<typename P::type> samples;
  for (std::uint64_t i = 1; i <= 64; ++i) samples.push_back(make(i));
  for (auto _ : state) {
    auto cdr = svc::encode_cdr<P>(samples[seq % samples.size()]);
    rec::Message m;
    m.channel_id = *channel;
    m.sequence = static_cast<std::uint32_t>(++seq);
    m.log_time = m.publish_time = 1765000000000000000ull + seq * 33333333ull;
    m.data = std::move(*cdr);
    bytes += m.data.size();
    if (!(*writer)->write(m).ok()) state.SkipWithError("write failed");
  }
  if (!(*writer)->close().ok()) state.SkipWithError("close failed");
  state.SetItemsProcessed(static_cast<std::int64_t>(seq));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["file_per_cdr"] = static_cast<double>((*writer)->bytes_written()) / static_cast<double>(bytes ? bytes : 1);
  fs::remove(path);
}

void BM_RecordFrame(benchmark::State& state) { write_bench<afeis::msg::GestureFramePubSubType>(state, frame); }
void BM_RecordPreview(benchmark::State& state) { write_bench<afeis::msg::CameraPreviewPubSubType>(state, preview); }

const std::vector<std::int64_t> kCompressions = {static_cast<std::int64_t>(rec::Compression::kNone),
                                                 static_cast<std::int64_t>(rec::Compression::kZstd),
                                                 static_cast<std::int64_t>(rec::Compression::kLz4)};
BENCHMARK(BM_RecordFrame)->ArgsProduct({kCompressions})->ArgNames({"compression(0none,1zstd,2lz4)"});
BENCHMARK(BM_RecordPreview)->ArgsProduct({kCompressions})->ArgNames({"compression(0none,1zstd,2lz4)"});

// ---- --demo: the recorder's CPU beside the demo ----

// Starts `args` with its standard output to /dev/null (the table is ours).
pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

struct Used {
  int code = -1;
  double cpu_s = 0;  // user + system, the process and every child it waited for
};

Used wait_for(pid_t pid) {
  int status = 0;
  rusage ru{};
  Used u;
  if (wait4(pid, &status, 0, &ru) != pid) return u;
  u.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  u.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
  return u;
}

int run_demo_table(int runs, int domain) {
  const std::string afeis = AFEIS_BINARY;
  const std::string out = (fs::temp_directory_path() / ("afeis_recording_bench_" + std::to_string(getpid()) + ".mcap")).string();
  std::printf("afeis demo (the worked example, recognizer at 30 fps), %d runs each, alternating, domain %d\n", runs, domain);
  std::printf("%-8s %12s %12s %14s %12s\n", "run", "demo CPU s", "wall s", "recorder CPU s", "file MB");
  double cpu[2] = {0, 0}, wall[2] = {0, 0}, rec_cpu = 0, mb = 0;
  for (int i = 0; i < 2 * runs; ++i) {
    const bool with = i % 2 == 1;
    pid_t recorder = -1;
    if (with) {
      recorder = spawn({afeis, "record", "--out", out, "--domain", std::to_string(domain), "--log-level", "warn"});
      // The recorder needs no head start: it is a reader of durable topics
      // and the recognizer's script waits for its readers.
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Used demo = wait_for(spawn({afeis, "demo", "--headless", "--domain", std::to_string(domain)}));
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Used r;
    if (with) {
      kill(recorder, SIGINT);
      r = wait_for(recorder);
      rec_cpu += r.cpu_s;
      std::error_code ec;
      mb += static_cast<double>(fs::file_size(out, ec)) / 1e6;
    }
    if (demo.code != 0 || (with && r.code != 0)) {
      std::fprintf(stderr, "run %d: demo exited %d, recorder %d\n", i, demo.code, r.code);
      return 1;
    }
    cpu[with] += demo.cpu_s;
    wall[with] += w;
    std::printf("%-8s %12.2f %12.1f %14s %12s\n", with ? "with" : "without", demo.cpu_s, w,
                with ? std::to_string(r.cpu_s).substr(0, 5).c_str() : "-",
                with ? std::to_string(static_cast<double>(fs::file_size(out)) / 1e6).substr(0, 5).c_str() : "-");
  }
  std::error_code ec;
  fs::remove(out, ec);
  std::printf("\nmean demo CPU without: %.2f s, with: %.2f s (ratio %.3f)\n", cpu[0] / runs, cpu[1] / runs,
              cpu[1] / cpu[0]);
  std::printf("recorder: %.2f s CPU per run = %.1f %% of the demo's CPU, %.2f %% of one core over the run; %.2f MB a run\n",
              rec_cpu / runs, 100.0 * rec_cpu / cpu[1], 100.0 * rec_cpu / wall[1], mb / runs);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--demo") == 0 && i + 1 < argc) {
      int domain = 47;
      for (int j = 1; j + 1 < argc; ++j) {
        if (std::strcmp(argv[j], "--domain") == 0) domain = std::atoi(argv[j + 1]);
      }
      return run_demo_table(std::max(1, std::atoi(argv[i + 1])), domain);
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
