// afeis trials: the paper's field trials (its table "Interaction Result
// associated with Empty Gesture Definitions") on the synthetic diver, in
// simulated time, without DDS. The work is in tools/trials (afeis_trials);
// this file reads the flags and prints the table, the report and the chart.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/model_file.hpp"
#include "afeis/common/data_dir.hpp"
#include "afeis/common/files.hpp"
#include "afeis/common/flags.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/trials/trials.hpp"
#include "afeis/trials/variants.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "confirmation_flags.hpp"

namespace afeis::app {
namespace {

namespace ki = afeis::interpreter;
namespace tr = afeis::trials;
namespace fs = std::filesystem;

constexpr int kTasks = 8;

// The recognizer's rejection threshold as the trials run it by default
// (docs/field-trials.md, "Measured: ..."): the shipped model's 0.95 refuses
// the signs of some divers again and again; 0.8 lets a sign through that
// the diver could only repeat, and read-back catches what it gets wrong.
// The reject class stays whatever the threshold.
constexpr const char* kTrialRejectThreshold = "0.8";

// The edge filter as the trials run it by default (docs/confirmation.md,
// "Tuned on the field trials"): a longer window against passing shapes, and
// a gap before the same gesture again against a held sign taken twice.
ki::ConfirmationConfig trial_filter() {
  ki::ConfirmationConfig c;
  c.edge_window_ms = 600;
  c.repeat_gap_ms = 400;
  return c;
}

// The paper's table: successes of 10 per task (rows 1-8) and variant
// (minimal, ten, none), and its empty FN / PARAM counts of the minimal row.
constexpr int kPaperSuccess[kTasks][3] = {{10, 10, 8}, {10, 10, 9}, {10, 10, 9}, {10, 10, 7},
                                          {10, 10, 9}, {10, 9, 7},  {10, 10, 9}, {9, 10, 7}};
constexpr int kPaperMinimalEmpty[kTasks][2] = {{45, 46}, {44, 46}, {45, 45}, {45, 46},
                                               {45, 44}, {43, 44}, {44, 45}, {44, 44}};
int paper_success(int task, tr::Variant v) { return kPaperSuccess[task - 1][static_cast<int>(v)]; }
tr::EmptySlots paper_empty(int task, tr::Variant v) {
  if (v == tr::Variant::kTen) return {10, 10};
  if (v == tr::Variant::kNone) return {0, 0};
  return {kPaperMinimalEmpty[task - 1][0], kPaperMinimalEmpty[task - 1][1]};
}

// A comma-separated list for --`flag`, each item read by `one` (nullopt: not
// a valid item, `what` says what is), none given twice.
template <typename T, typename One>
Result<std::vector<T>> parse_list(const std::string& flag, const std::string& text, const std::string& what,
                                  One one) {
  std::vector<T> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const std::optional<T> v = one(item);
    if (!v) return Error{"--" + flag + ": '" + item + "' " + what};
    if (std::find(out.begin(), out.end(), *v) != out.end()) return Error{"--" + flag + ": '" + item + "' given twice"};
    out.push_back(*v);
  }
  if (out.empty()) return Error{"--" + flag + ": nothing given"};
  return out;
}

// "1,4,8" → {1, 4, 8}: each a task 1-8.
Result<std::vector<int>> parse_tasks(const std::string& text) {
  return parse_list<int>("tasks", text, "is not a task (tasks are 1 to 8, e.g. --tasks 1,4)",
                         [](const std::string& item) -> std::optional<int> {
                           char* end = nullptr;
                           const long v = std::strtol(item.c_str(), &end, 10);
                           if (item.empty() || *end != '\0' || v < 1 || v > kTasks) return std::nullopt;
                           return static_cast<int>(v);
                         });
}

Result<std::vector<tr::Variant>> parse_variants(const std::string& text) {
  return parse_list<tr::Variant>("variants", text, "is not a variant (minimal, ten or none)",
                                 [](const std::string& item) { return tr::variant_from_string(item); });
}

// What one cell of the table measured.
struct CellSummary {
  int task = 0;
  tr::Variant variant = tr::Variant::kMinimal;
  tr::EmptySlots empty;
  int n = 0;
  int outcomes[tr::kOutcomes] = {};
  tr::SignalErrors signals;  // summed
  double seconds = 0.0;      // summed simulated time
  int undo = 0, abort = 0, second_hand = 0;
  int success() const { return outcomes[static_cast<int>(tr::Outcome::kSuccess)]; }
  int count(tr::Outcome o) const { return outcomes[static_cast<int>(o)]; }
};

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : " ") + s;
  return out;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The table: the paper's and ours side by side, then the failures.
std::string table_text(const std::vector<CellSummary>& cells, bool markdown) {
  std::ostringstream o;
  const char* sep = markdown ? " | " : "  ";
  auto row = [&](const std::vector<std::string>& items) {
    if (markdown) o << "| ";
    for (std::size_t i = 0; i < items.size(); ++i) o << (i ? sep : "") << items[i];
    o << (markdown ? " |\n" : "\n");
  };
  row({"task", "variant", "empty FN/PARAM (paper)", "empty FN/PARAM (ours)", "paper S/F", "ours S/F",
       "no program", "wrong program", "extra program", "missed", "extra", "wrong gesture", "mean time [s]"});
  if (markdown) o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CellSummary& c : cells) {
    const tr::EmptySlots pe = paper_empty(c.task, c.variant);
    const int ps = paper_success(c.task, c.variant);
    row({std::to_string(c.task), tr::variant_name(c.variant), std::to_string(pe.fn) + "/" + std::to_string(pe.param),
         std::to_string(c.empty.fn) + "/" + std::to_string(c.empty.param),
         std::to_string(ps) + "/" + std::to_string(10 - ps),
         std::to_string(c.success()) + "/" + std::to_string(c.n - c.success()),
         std::to_string(c.count(tr::Outcome::kNoProgram)), std::to_string(c.count(tr::Outcome::kWrongProgram)),
         std::to_string(c.count(tr::Outcome::kExtraProgram)), std::to_string(c.signals.missed),
         std::to_string(c.signals.extra), std::to_string(c.signals.wrong), fixed(c.seconds / std::max(1, c.n), 1)});
  }
  return o.str();
}

// A bar chart: per task, ours per variant as bars, the paper's as a black tick.
cv::Mat3b chart(const std::vector<CellSummary>& cells, const std::vector<tr::Variant>& variants) {
  const int groups = static_cast<int>(cells.size() / std::max<std::size_t>(1, variants.size()));
  const int bar = 22, gap = 18, left = 60, top = 40, plot_h = 300;
  const int width = left + groups * (static_cast<int>(variants.size()) * bar + gap) + 160;
  cv::Mat3b img(top + plot_h + 60, std::max(width, 420), cv::Vec3b(255, 255, 255));
  const cv::Scalar colours[] = {cv::Scalar(180, 119, 31), cv::Scalar(14, 127, 255), cv::Scalar(40, 39, 214)};
  auto y_of = [&](double share) { return top + static_cast<int>((1.0 - share) * plot_h); };
  for (int p = 0; p <= 10; p += 2) {
    const int y = y_of(p / 10.0);
    cv::line(img, {left, y}, {img.cols - 150, y}, cv::Scalar(220, 220, 220), 1);
    cv::putText(img, std::to_string(p * 10) + "%", {8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::putText(img, "afeis trials: successes per task and keymap variant (tick: the paper's)", {left, 22},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellSummary& c = cells[i];
    const int g = static_cast<int>(i / variants.size()), k = static_cast<int>(i % variants.size());
    const int x = left + gap / 2 + g * (static_cast<int>(variants.size()) * bar + gap) + k * bar;
    const double share = c.n > 0 ? static_cast<double>(c.success()) / c.n : 0.0;
    cv::rectangle(img, {x, y_of(share)}, {x + bar - 3, y_of(0.0)}, colours[static_cast<int>(c.variant)], cv::FILLED);
    const int py = y_of(paper_success(c.task, c.variant) / 10.0);
    cv::line(img, {x - 1, py}, {x + bar - 2, py}, cv::Scalar(0, 0, 0), 2);
    if (k == 0) {
      cv::putText(img, "task " + std::to_string(c.task), {x, y_of(0.0) + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const int y = top + 20 + static_cast<int>(k) * 22;
    cv::rectangle(img, {img.cols - 140, y - 10}, {img.cols - 126, y + 2}, colours[static_cast<int>(variants[k])],
                  cv::FILLED);
    cv::putText(img, tr::variant_name(variants[k]), {img.cols - 120, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace

int run_trials(const std::vector<std::string>& args) {
  Flags flags("afeis trials", "[--n N] [--seed S] [--tasks 1,2,..] [--variants minimal,ten,none] [--report FILE]",
              "The paper's field trials on the synthetic diver: for each task (the golden programs\n"
              "tests/interpreter/golden/taskN_*.afeis) and keymap variant, N interactions of a\n"
              "seeded diver signing it; every frame goes through segmentation, the CNN, the\n"
              "confirmation filter and the interpreter, in this process and in simulated time\n"
              "(no DDS). An interaction succeeds when exactly the task's programs are sent.\n"
              "Prints the paper's table beside ours, the failures and the mean time per\n"
              "interaction; the last line is JSON. The same seed gives the same table whatever\n"
              "--threads. docs/field-trials.md tells the diver and the variants.");
  flags.value("n", "N", "interactions per cell", "100")
      .value("seed", "S", "random seed of the divers", "1")
      .value("tasks", "LIST", "tasks, 1 to 8", "1,2,3,4,5,6,7,8")
      .value("variants", "LIST", "keymap variants: minimal, ten, none", "minimal,ten,none")
      .value("mode", "MODE", "the confirmation filter: edge or window", "edge")
      .value("rejection", "on|off", "the unknown-gesture rejection (reject class and threshold)", "on")
      .value("reject-threshold", "P", "a gesture below this probability is unknown; 'model': the model file's",
             kTrialRejectThreshold)
      .value("feedback", "KIND", "what the diver sees: none, display or readback (docs/field-trials.md)", "readback")
      .value("show-signals", "on|off", "the display also lists the signals taken, newest last", "on")
      .value("report", "FILE", "also write a markdown report, and FILE's name with .png: a bar chart")
      .value("keymap-out", "DIR", "write the variants' keymaps to DIR/taskN-VARIANT/")
      .value("threads", "T", "interactions run at once; 0: every core", "0")
      .value("size", "WxH", "rendered frame size [px]", "320x240")
      .value("fps", "F", "camera frames per second", "15")
      .value("model", "FILE", "the gesture model (default: the shipped one)")
      .value("golden", "DIR", "the task files (default: the source tree's tests/interpreter/golden)")
      .value("root", "DIR", "what a task's '// keymaps:' path is relative to (default: the source tree)");
  add_confirmation_flags(flags, trial_filter());
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto n = flags.get_int("n", 1, 100000);
  if (!n.ok()) return flags.usage_error(n.error().message);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  if (!seed.ok()) return flags.usage_error(seed.error().message);
  auto threads = flags.get_int("threads", 0, 256);
  if (!threads.ok()) return flags.usage_error(threads.error().message);
  auto fps = flags.get_double("fps", 5.0, 120.0);
  if (!fps.ok()) return flags.usage_error(fps.error().message);
  auto size = parse_size("size", *flags.get("size"));
  if (!size.ok()) return flags.usage_error(size.error().message);
  auto tasks = parse_tasks(*flags.get("tasks"));
  if (!tasks.ok()) return flags.usage_error(tasks.error().message);
  auto variants = parse_variants(*flags.get("variants"));
  if (!variants.ok()) return flags.usage_error(variants.error().message);
  auto confirmation = confirmation_config(flags, "mode", trial_filter());
  if (!confirmation.ok()) return flags.usage_error(confirmation.error().message);
  const ki::ConfirmationConfig filter_config = *confirmation;
  const tr::FilterFactory filters = [filter_config] { return ki::make_confirmation_filter(filter_config); };
  const std::string rejection = *flags.get("rejection");
  if (rejection != "on" && rejection != "off") {
    return flags.usage_error("--rejection must be 'on' or 'off', got '" + rejection + "'");
  }
  const auto feedback = tr::feedback_from_string(*flags.get("feedback"));
  if (!feedback) {
    return flags.usage_error("--feedback must be 'none', 'display' or 'readback', got '" + *flags.get("feedback") + "'");
  }
  const std::string show_signals = *flags.get("show-signals");
  if (show_signals != "on" && show_signals != "off") {
    return flags.usage_error("--show-signals must be 'on' or 'off', got '" + show_signals + "'");
  }
  const std::string report = flags.get("report").value_or("");
  const std::string chart_path = report.empty() ? "" : fs::path(report).replace_extension(".png").string();
  if (!report.empty()) {
    for (const std::string& out : {report, chart_path})
      if (Status s = check_output_file(out); !s.ok()) return flags.usage_error("--report " + s.message());
  }
  if (flags.has("keymap-out")) {
    if (Status s = check_output_dir(*flags.get("keymap-out")); !s.ok()) return flags.usage_error("--keymap-out " + s.message());
  }
  const std::string root = flags.get("root").value_or(afeis::data_dir());
  const std::string golden = flags.get("golden").value_or(root + "/tests/interpreter/golden");
  const std::string model_path = flags.get("model").value_or(pipeline::default_model_path());
  auto model = cnn::load_model(model_path);
  if (!model.ok()) return flags.usage_error("--model " + model.error().message);
  if (*flags.get("reject-threshold") != "model") {
    auto threshold = flags.get_double("reject-threshold", 0.0, 1.0);
    if (!threshold.ok()) return flags.usage_error(threshold.error().message + " (or 'model')");
    model->reject_threshold = static_cast<float>(*threshold);
  }
  std::vector<std::string> vocabulary = model->class_names;
  if (cnn::reject_class_of(vocabulary) >= 0) vocabulary.pop_back();

  // The tasks and their variants, every keymap checked before the first frame.
  std::vector<tr::Task> task_list;
  for (int t : *tasks) {
    auto task = tr::find_task(golden, t);
    if (!task.ok()) return flags.usage_error(task.error().message);
    task_list.push_back(std::move(task.value()));
  }
  std::map<std::pair<int, int>, ki::KeymapSet> keymaps;
  std::vector<tr::Cell> cells;
  std::vector<CellSummary> summary;
  for (const tr::Task& task : task_list) {
    auto base = ki::load_keymap_set((fs::path(root) / task.keymaps).string(), &vocabulary);
    if (!base.ok()) return flags.usage_error(task.path + ": keymaps " + task.keymaps + ": " + base.error().message);
    for (tr::Variant v : *variants) {
      auto set = tr::make_variant(*base, v, task.signals(), vocabulary);
      if (!set.ok()) return flags.usage_error(task.path + ": " + set.error().message);
      if (flags.has("keymap-out")) {
        const fs::path dir = fs::path(*flags.get("keymap-out")) / ("task" + std::to_string(task.number) + "-" + tr::variant_name(v));
        std::error_code ec;
        fs::create_directories(dir, ec);
        auto files = tr::variant_files(*base, v, task.signals(), vocabulary);
        for (const auto& [name, text] : *files) {
          std::ofstream f(dir / name);
          f << text;
          if (!f) return flags.usage_error("--keymap-out " + (dir / name).string() + ": cannot write it");
        }
      }
      auto& stored = keymaps[{task.number, static_cast<int>(v)}];
      stored = std::move(set.value());
      CellSummary s;
      s.task = task.number;
      s.variant = v;
      s.empty = tr::count_empty(*stored.slot(0), vocabulary);
      summary.push_back(s);
      cells.push_back(tr::Cell{&task, tr::variant_name(v), &stored});
    }
  }

  tr::TrialSettings settings;
  settings.width = size->width;
  settings.height = size->height;
  settings.fps = *fps;
  settings.rejection = rejection == "on";
  settings.feedback = *feedback;
  settings.seed = static_cast<std::uint64_t>(*seed);
  settings.trace = !report.empty();
  settings.show_signals = show_signals == "on";
  const int thread_count = *threads > 0 ? static_cast<int>(*threads)
                                        : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::printf("afeis trials: %zu tasks x %zu variants x %lld interactions, seed %lld, filter %s, rejection %s, "
              "reject threshold %g, feedback %s, signals shown %s, %dx%d at %g frames/s, %d threads\n",
              task_list.size(), variants->size(), static_cast<long long>(*n), static_cast<long long>(*seed),
              flags.get("mode")->c_str(), rejection.c_str(), static_cast<double>(model->reject_threshold), tr::feedback_name(*feedback), show_signals.c_str(), settings.width, settings.height, settings.fps, thread_count);
  std::fflush(stdout);
  const tr::TrialRunner runner(*model, settings, filters);
  Progress progress("afeis trials");
  const auto start = std::chrono::steady_clock::now();
  auto results = runner.run(cells, static_cast<int>(*n), thread_count,
                            [&progress](std::int64_t done, std::int64_t total) { progress(done, total); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!results.ok()) {
    std::cerr << "afeis trials: " << results.error().message << "\n";
    return kExitFailed;
  }
  long long frames = 0;
  double seconds = 0.0;
  std::ostringstream failures;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    CellSummary& s = summary[c];
    for (std::size_t k = 0; k < results->at(c).size(); ++k) {
      const tr::InteractionResult& r = results->at(c)[k];
      ++s.n;
      ++s.outcomes[static_cast<int>(r.outcome)];
      s.signals.missed += r.errors.missed;
      s.signals.extra += r.errors.extra;
      s.signals.wrong += r.errors.wrong;
      s.seconds += r.duration_s;
      s.undo += r.undo;
      s.abort += r.abort;
      s.second_hand += r.second_hand;
      frames += r.frames;
      seconds += r.duration_s;
      if (r.outcome == tr::Outcome::kSuccess) continue;
      failures << "- task " << s.task << " " << tr::variant_name(s.variant) << " #" << k << ": "
               << tr::outcome_name(r.outcome) << (r.undo ? ", undo" : "") << (r.abort ? ", abort" : "")
               << (r.second_hand ? ", second hand" : "") << "; meant `" << join(r.intended) << "`, confirmed `"
               << join(r.confirmed) << "`" << (r.sent.empty() ? "" : ", sent `" + join(r.sent) + "`") << "\n";
      if (!r.trace.empty()) {
        failures << "\n  ```\n";
        for (const std::string& line : r.trace) failures << "  " << line << "\n";
        failures << "  ```\n\n";
      }
    }
  }
  const std::string table = table_text(summary, false);
  std::cout << "\n" << table;
  int successes = 0, total = 0, wrong = 0;
  double min_rate = 1.0;
  for (const CellSummary& s : summary) {
    successes += s.success();
    total += s.n;
    wrong += s.count(tr::Outcome::kWrongProgram);
    min_rate = std::min(min_rate, s.n > 0 ? static_cast<double>(s.success()) / s.n : 0.0);
  }
  std::ostringstream totals;
  totals << "successes " << successes << " of " << total << "; a different program sent " << wrong
         << " times; mean time per interaction " << fixed(seconds / std::max(1, total), 1) << " s (simulated); "
         << frames << " frames in " << fixed(wall, 1) << " s of wall clock (" << fixed(static_cast<double>(frames) / std::max(1e-9, wall), 0)
         << " frames/s)\n";
  std::cout << "\n" << totals.str();

  if (!report.empty()) {
    std::ofstream md(report);
    md << "# afeis trials\n\n`afeis trials " << join(args) << "`\n\n"
       << "Filter `" << *flags.get("mode") << "`, rejection " << rejection << " (threshold "
       << model->reject_threshold << "), feedback "
       << tr::feedback_name(*feedback) << ", signals shown " << show_signals << ", " << settings.width << "x"
       << settings.height << " at " << settings.fps << " frames/s, seed " << *seed << ".\n\n"
       << table_text(summary, true) << "\n" << totals.str() << "\n![chart](" << fs::path(chart_path).filename().string()
       << ")\n\n## Failed interactions\n\n" << (failures.str().empty() ? "None.\n" : failures.str());
    if (!md) {
      std::cerr << "afeis trials: " << report << ": cannot write the report\n";
      return kExitFailed;
    }
    if (!cv::imwrite(chart_path, chart(summary, *variants))) {
      std::cerr << "afeis trials: " << chart_path << ": cannot write the chart\n";
      return kExitFailed;
    }
  }
  std::ostringstream json;
  json << "{\"cells\":[";
  for (std::size_t i = 0; i < summary.size(); ++i) {
    const CellSummary& s = summary[i];
    json << (i ? "," : "") << "{\"task\":" << s.task << ",\"variant\":\"" << tr::variant_name(s.variant)
         << "\",\"success\":" << s.success() << ",\"n\":" << s.n
         << ",\"wrong_program\":" << s.count(tr::Outcome::kWrongProgram) << "}";
  }
  json << "],\"min_success_rate\":" << ki::json_number(min_rate) << "}";
  std::cout << json.str() << "\n";
  return kExitOk;
}

}  // namespace afeis::app
