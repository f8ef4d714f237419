// The field trials: the golden tasks read, the diver planned, and each
// interaction run through the whole per-frame path (trials.hpp).
#include "afeis/trials/trials.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <mutex>
#include <sstream>
#include <thread>

#include "afeis/common/text_file.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/synth/random.hpp"
#include "afeis/trials/diver.hpp"

namespace afeis::trials {

namespace ki = afeis::interpreter;
namespace sy = afeis::synth;

namespace {

constexpr double kPi = 3.14159265358979323846;

double draw(sy::Rng& r, const Between& b) { return r.uniform(b.lo, b.hi); }

// The value of `// name: value` on `line`, trimmed; false if it has none.
bool directive(const std::string& line, const std::string& name, std::string* value) {
  const std::string tag = "// " + name + ":";
  const auto at = line.find(tag);
  if (at == std::string::npos) return false;
  *value = line.substr(at + tag.size());
  value->erase(0, value->find_first_not_of(' '));
  value->erase(value->find_last_not_of(" \r") + 1);
  return true;
}

// An index into `count` (> 0) items from a uniform draw u in [0, 1).
std::size_t pick(double u, std::size_t count) {
  return std::min(count - 1, static_cast<std::size_t>(u * static_cast<double>(count)));
}

const char* disposition_name(ki::Disposition d) {
  switch (d) {
    case ki::Disposition::kAccepted: return "accepted";
    case ki::Disposition::kIgnored: return "ignored";
    case ki::Disposition::kUndone: return "undone";
    case ki::Disposition::kAborted: return "aborted";
    case ki::Disposition::kRejected: return "refused";
  }
  return "?";
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

// One frame as the trace keeps it: the script step, whether it was held,
// and what the recognizer read ("-" no hand, "?A" a hand refused as
// unknown whose most probable gesture was A).
struct FrameNote {
  double t_s = 0.0;
  int step = 0;
  bool held = false;
  std::string read;
};

// The trace's lines (InteractionResult::trace): each sign of `script` held,
// with what its frames were read as, most first, merged in time order with
// `events` (time, line: the signals confirmed, the diver's decisions).
std::vector<std::string> make_trace(const sy::Script& script, const std::vector<FrameNote>& frames,
                                    std::vector<std::pair<double, std::string>> events, double fps) {
  std::vector<std::pair<double, std::string>> lines;
  std::vector<std::vector<const FrameNote*>> of_step(script.steps.size());
  for (const FrameNote& f : frames)
    if (f.held && f.step >= 0 && static_cast<std::size_t>(f.step) < of_step.size())
      of_step[static_cast<std::size_t>(f.step)].push_back(&f);
  for (std::size_t i = 0; i < script.steps.size(); ++i) {
    if (script.steps[i].gesture == "-" || of_step[i].empty()) continue;
    std::vector<std::pair<std::string, int>> counts;
    for (const FrameNote* f : of_step[i]) {
      auto it = std::find_if(counts.begin(), counts.end(), [f](const auto& c) { return c.first == f->read; });
      if (it == counts.end()) counts.emplace_back(f->read, 1); else ++it->second;
    }
    std::stable_sort(counts.begin(), counts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    std::string line = "sign " + script.steps[i].gesture + " " + seconds_text(static_cast<double>(of_step[i].size()) / fps) + ":";
    for (const auto& [read, n] : counts) line += " " + read + "x" + std::to_string(n);
    lines.emplace_back(of_step[i].front()->t_s, line);
  }
  lines.insert(lines.end(), events.begin(), events.end());
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [t, line] : lines) out.push_back(seconds_text(t) + " " + line);
  return out;
}

double bump(double local, double length) {
  return length > 0.0 ? std::sin(kPi * std::clamp(local / length, 0.0, 1.0)) : 0.0;
}

}  // namespace

std::vector<std::string> Task::signals() const {
  std::vector<std::string> out;
  for (const auto& s : statements) out.insert(out.end(), s.begin(), s.end());
  return out;
}

Result<Task> read_task(const std::string& path, int number) {
  AFEIS_TRY(text, read_text_file(path, "task file"));
  Task t;
  t.number = number;
  t.path = path;
  std::istringstream in(*text);
  std::string line, v;
  while (std::getline(in, line)) {
    if (directive(line, "keymaps", &v)) t.keymaps = v;
    if (directive(line, "expect", &v) && v.find("\"kind\":\"program\"") != std::string::npos) {
      t.expected_programs.push_back(v);
    }
    auto signals = ki::split_signals(line);
    if (!signals.empty()) t.statements.push_back(std::move(signals));
  }
  if (t.keymaps.empty()) return Error{path + ": no '// keymaps: DIR' line"};
  if (t.statements.empty()) return Error{path + ": no signals"};
  if (t.expected_programs.empty()) return Error{path + ": no '// expect:' line of a program"};
  return t;
}

Result<Task> find_task(const std::string& dir, int number) {
  namespace fs = std::filesystem;
  const std::string prefix = "task" + std::to_string(number) + "_";
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) == 0 && it->path().extension() == ".afeis") found.push_back(it->path().string());
  }
  if (ec) return Error{dir + ": cannot read the task folder: " + ec.message()};
  if (found.size() != 1) {
    return Error{dir + ": " + std::to_string(found.size()) + " files " + prefix + "*.afeis for task " +
                 std::to_string(number) + " (need one)"};
  }
  return read_task(found.front(), number);
}

Performance plan_interaction(const Task& task, const ki::KeymapSet& keymaps, const DiverModel& d,
                             std::uint64_t seed, std::uint64_t index) {
  sy::Rng r = sy::Rng::for_item(seed, sy::hash_words(static_cast<std::uint64_t>(task.number), index), 11);
  Performance perf;
  const DiverStart start = draw_start(r, d, seed, task.number, index);
  const double hold = start.hold, move = start.move;
  perf.options = start.options;

  // Every draw below happens whatever the keymap, so that the diver is the
  // same in every variant (only which wrong sign differs).
  const ki::Keymap* k = keymaps.slot(0);
  const std::string undo = k != nullptr ? k->gesture_for(ki::SystemSymbol::kUndo) : "";
  const std::string abort = k != nullptr ? k->gesture_for(ki::SystemSymbol::kAbort) : "";
  std::vector<std::vector<std::string>> statements = task.statements;
  const bool want_undo = r.bernoulli(d.undo_probability);
  const double undo_at = r.uniform(), undo_which = r.uniform();
  const bool want_abort = r.bernoulli(d.abort_probability);
  const double abort_statement = r.uniform(), abort_at = r.uniform();
  if (want_undo && !undo.empty() && k != nullptr) {
    // A slip: a sign replaced by another of the same kind, seen, taken back.
    if (const auto slip = plan_slip(statements, *k, undo_at, undo_which)) {
      auto& st = statements[slip->statement];
      st.insert(st.begin() + static_cast<std::ptrdiff_t>(slip->at), {slip->wrong, undo});
      perf.undo = true;
    }
  }
  if (want_abort && !abort.empty()) {
    // Part of a statement, ABORT, the hand down, then the statement again.
    const std::size_t s = pick(abort_statement, statements.size());
    if (statements[s].size() >= 2) {
      const std::size_t cut = 1 + pick(abort_at, statements[s].size() - 1);
      std::vector<std::string> part(statements[s].begin(), statements[s].begin() + static_cast<std::ptrdiff_t>(cut));
      part.push_back(abort);
      statements.insert(statements.begin() + static_cast<std::ptrdiff_t>(s), part);
      perf.abort = true;
    }
  }

  const auto& table = sy::gesture_table();
  auto& steps = perf.script.steps;
  perf.script.name = "task " + std::to_string(task.number) + " interaction " + std::to_string(index);
  steps.push_back(script_step("-", d.lead_in_s, 0.0));
  for (std::size_t s = 0; s < statements.size(); ++s) {
    if (s > 0) steps.push_back(script_step("-", d.between_statements_s, 0.0));
    for (std::size_t j = 0; j < statements[s].size(); ++j) {
      const std::string& g = statements[s][j];
      append_sign(r, d, hold, move, g, j > 0, &steps, &perf.disturbances);
      perf.intended.push_back(g);
    }
  }
  steps.push_back(script_step("-", d.lead_out_s, 0.0));
  if (r.bernoulli(d.second_hand_probability)) {
    Disturbance dist;
    dist.kind = Disturbance::Kind::kSecondHand;
    dist.length_s = draw(r, d.second_hand_s);
    dist.t0_s = r.uniform(d.lead_in_s, std::max(d.lead_in_s, perf.script.duration_s() - dist.length_s));
    dist.amount = r.bernoulli(0.5) ? 1.6 : -1.6;
    dist.gesture = static_cast<int>(r.choice(table.size()));
    dist.share = draw(r, d.second_hand_share);
    perf.disturbances.push_back(dist);
  }
  return perf;
}

struct TrialRunner::Worker {
  Worker(const cnn::Model& model, const segment::SegmentConfig& segmentation)
      : recognizer(model, segmentation, 1) {}
  pipeline::Recognizer recognizer;
  sy::FrameScratch scratch, second_scratch;
  cv::Mat3b frame, second_frame;
};

TrialRunner::TrialRunner(const cnn::Model& model, TrialSettings settings, FilterFactory filters)
    : model_(model), settings_(std::move(settings)), filters_(std::move(filters)) {
  sy::SynthConfig config;
  config.width = settings_.width;
  config.height = settings_.height;
  renderer_ = std::make_unique<sy::SceneRenderer>(config);
}

TrialRunner::~TrialRunner() = default;

Result<InteractionResult> TrialRunner::run_one(const Cell& cell, std::uint64_t index, Worker* w) const {
  AFEIS_TRY(filter, filters_());
  ki::InterpreterOptions io;
  io.read_back = settings_.feedback == Feedback::kReadBack;
  ki::Interpreter interpreter(*cell.keymaps, io);
  InteractionResult out;
  w->recognizer.forget_hand();  // the last interaction's: each one depends on its index alone

  // What the display shows, each change with its time: the diver acts on it
  // a reaction time later.
  Display display;
  std::vector<std::pair<std::int64_t, Display>> shown{{std::numeric_limits<std::int64_t>::min(), display}};
  std::vector<std::string> before;  // the statement in progress before the signal fed
  auto gestures = [&interpreter] {
    std::vector<std::string> g;
    for (const ki::Signal& s : interpreter.pending()) g.push_back(s.gesture);
    return g;
  };
  auto handle = [&](const std::vector<ki::Event>& events, const std::string* gesture) {
    for (const ki::Event& e : events) {
      switch (e.kind) {
        case ki::Event::Kind::kProgram:
          out.sent.push_back(ki::to_json(e));
          [[fallthrough]];
        case ki::Event::Kind::kDefine:
        case ki::Event::Kind::kSet:
        case ki::Event::Kind::kKeymap:
          ++display.completed;
          display.last_completed = before;
          if (gesture != nullptr && !io.read_back) display.last_completed.push_back(*gesture);
          break;
        case ki::Event::Kind::kAbort:
          ++display.dropped;
          break;
        case ki::Event::Kind::kError:
          // Refused alone (read-back) the statement stays: nothing dropped.
          if (!before.empty() && !interpreter.in_statement()) ++display.dropped;
          break;
        case ki::Event::Kind::kSkip:
          break;
      }
    }
  };
  auto show = [&](std::int64_t t_ms) {
    display.pending = gestures();
    display.awaiting = interpreter.awaiting_confirmation();
    if (display != shown.back().second || display.taken.size() != shown.back().second.taken.size())
      shown.emplace_back(t_ms, display);
  };
  std::vector<FrameNote> frame_notes;
  std::vector<std::pair<double, std::string>> event_notes;
  auto accept = [&](const std::vector<ki::ConfirmedSignal>& signals) {
    for (const ki::ConfirmedSignal& s : signals) {
      out.confirmed.push_back(s.gesture);
      before = gestures();
      const ki::FeedResult fed = interpreter.feed(s.gesture, s.t_ms);
      display.taken.push_back(s.gesture);
      handle(fed.events, &s.gesture);
      show(s.t_ms);
      if (settings_.trace) {
        std::string line = "=> " + s.gesture + " " + disposition_name(fed.disposition) + ", shown:";
        for (const std::string& g : display.pending) line += " " + g;
        if (display.awaiting) line += " (awaiting CONFIRM)";
        event_notes.emplace_back(static_cast<double>(s.t_ms) / 1000.0, line);
      }
    }
  };
  const auto& names = w->recognizer.class_names();
  std::vector<double> hold_start;
  // Frame i of `timeline` through the whole path.
  auto play = [&](const sy::ScriptTimeline& timeline, const std::vector<Disturbance>& disturbances, double closer,
                  int i) -> Status {
    const sy::FrameTruth truth = timeline.truth(i);
    sy::FrameParams p = timeline.frame(i);
    const double t = truth.t_s;
    if (closer > 1.0) p.share = std::max(p.share, std::min(p.share * closer, settings_.diver.approach_share));
    const bool held = truth.kind == sy::FrameTruth::Kind::kGesture;
    if (hold_start.size() < timeline.script().steps.size()) hold_start.resize(timeline.script().steps.size(), -1.0);
    if (held && hold_start[static_cast<std::size_t>(truth.step)] < 0.0) hold_start[static_cast<std::size_t>(truth.step)] = t;
    const Disturbance* second = nullptr;
    for (const Disturbance& d : disturbances) {
      if (d.kind == Disturbance::Kind::kSecondHand) {
        if (t >= d.t0_s && t < d.t0_s + d.length_s) second = &d;
        continue;
      }
      if (!held || truth.step != d.step) continue;
      const double local = t - hold_start[static_cast<std::size_t>(d.step)] - d.t0_s;
      if (local < 0.0 || local >= d.length_s) continue;
      const double b = bump(local, d.length_s);
      if (d.kind == Disturbance::Kind::kEdge) {
        p.pos_x += (d.amount - p.pos_x) * b;
      } else {
        p.curtain = std::max(p.curtain, d.amount * b);
        p.bubbles = std::max(p.bubbles, 6);
      }
    }
    AFEIS_CHECK(renderer_->render(p, &w->scratch, &w->frame));
    if (second != nullptr) {
      // Another diver's glove, in front: the same water, its own hand.
      out.second_hand = true;
      sy::FrameParams q = p;
      q.gesture = second->gesture;
      q.gesture_to = -1;
      q.blend = q.relax = q.curtain = 0.0;
      q.visible = true;
      q.share = p.share * second->share;
      q.pos_x = second->amount * (1.0 - 2.0 * (t - second->t0_s) / second->length_s);
      q.pos_y = 0.3;
      q.scene_seed ^= 0x5ECD;
      AFEIS_CHECK(renderer_->render(q, &w->second_scratch, &w->second_frame));
      const sy::HandBuffers& h = w->second_scratch.hand;
      const cv::Rect r = h.drawn & cv::Rect(0, 0, w->frame.cols, w->frame.rows);
      w->second_frame(r).copyTo(w->frame(r), h.part(r));
    }
    ki::Recognition rec;
    rec.t_ms = std::llround(t * 1000.0);
    const pipeline::FrameResult f = w->recognizer.recognize(w->frame, rec.t_ms);
    const int cls = settings_.rejection ? f.class_index : (f.hand ? f.best : -1);
    if (cls >= 0 && static_cast<std::size_t>(cls) < names.size()) {
      rec.gesture = names[static_cast<std::size_t>(cls)];
      rec.confidence = f.confidence;
    }
    if (settings_.trace) {
      // A hand refused as unknown, with the gesture it was closest to: "?A".
      std::string read = rec.gesture ? *rec.gesture : "-";
      if (!rec.gesture && f.hand) read = "?" + (f.best >= 0 ? names[static_cast<std::size_t>(f.best)] : std::string());
      frame_notes.push_back({t, truth.step, held, read});
    }
    before = gestures();
    handle(interpreter.tick(rec.t_ms), nullptr);
    show(rec.t_ms);
    accept((*filter)->push(rec));
    ++out.frames;
    return Status::Ok();
  };

  sy::Script played;  // the script as it was played to its end, for the trace
  if (settings_.feedback == Feedback::kNone) {
    const Performance perf = plan_interaction(*cell.task, *cell.keymaps, settings_.diver, settings_.seed, index);
    sy::ScriptOptions options = perf.options;
    options.fps = settings_.fps;
    const sy::ScriptTimeline timeline(perf.script, options, renderer_->config());
    out.intended = perf.intended;
    out.undo = perf.undo;
    out.abort = perf.abort;
    for (int i = 0; i < timeline.frame_count(); ++i) AFEIS_CHECK(play(timeline, perf.disturbances, 1.0, i));
    if (settings_.trace) played = perf.script;
  } else {
    ClosedLoopDiver diver(*cell.task, *cell.keymaps, settings_.diver, settings_.seed, index,
                          settings_.feedback == Feedback::kReadBack, settings_.show_signals);
    diver.trace = settings_.trace;
    out.undo = diver.undo;
    out.abort = diver.abort;
    sy::ScriptOptions options = diver.options();
    options.fps = settings_.fps;
    // The frames the script has so far: ScriptTimeline's count.
    auto frames_of = [&](double end_s) { return static_cast<int>(std::ceil(end_s * settings_.fps - 1e-6)); };
    // What was shown at `t_s`, the latest change at or before it.
    auto seen_at = [&](double t_s) {
      const std::int64_t t_ms = std::llround(t_s * 1000.0);
      auto it = std::upper_bound(shown.begin(), shown.end(), t_ms,
                                 [](std::int64_t v, const std::pair<std::int64_t, Display>& e) { return v < e.first; });
      return (it - 1)->second;
    };
    std::optional<sy::ScriptTimeline> timeline;
    for (int i = 0;; ++i) {
      bool grew = !timeline.has_value();
      while (!diver.finished() && i >= frames_of(diver.end_s())) {
        diver.act(seen_at(diver.end_s() - diver.reaction_s()));
        grew = true;
      }
      if (i >= frames_of(diver.end_s())) break;
      if (grew) timeline.emplace(diver.script(), options, renderer_->config());
      AFEIS_CHECK(play(*timeline, diver.disturbances(), diver.closer_at(i / settings_.fps), i));
    }
    out.intended = diver.signed_signs();
    if (settings_.trace) {
      played = diver.script();
      event_notes.insert(event_notes.end(), diver.decisions().begin(), diver.decisions().end());
    }
  }
  const std::int64_t end_ms = std::llround(out.frames / settings_.fps * 1000.0) + settings_.flush_ms;
  accept((*filter)->flush(end_ms));
  before = gestures();
  handle(interpreter.tick(end_ms), nullptr);
  out.duration_s = out.frames / settings_.fps;
  out.outcome = classify(cell.task->expected_programs, out.sent);
  out.errors = align_signals(out.intended, out.confirmed);
  if (settings_.trace) out.trace = make_trace(played, frame_notes, std::move(event_notes), settings_.fps);
  return out;
}

const char* feedback_name(Feedback f) {
  switch (f) {
    case Feedback::kNone: return "none";
    case Feedback::kDisplay: return "display";
    case Feedback::kReadBack: return "readback";
  }
  return "?";
}

std::optional<Feedback> feedback_from_string(const std::string& s) {
  for (Feedback f : {Feedback::kNone, Feedback::kDisplay, Feedback::kReadBack})
    if (s == feedback_name(f)) return f;
  return std::nullopt;
}

Result<std::vector<std::vector<InteractionResult>>> TrialRunner::run(
    const std::vector<Cell>& cells, int n, int threads,
    const std::function<void(std::int64_t, std::int64_t)>& progress) const {
  const std::int64_t total = static_cast<std::int64_t>(cells.size()) * n;
  std::vector<std::vector<InteractionResult>> results(cells.size(), std::vector<InteractionResult>(static_cast<std::size_t>(n)));
  std::atomic<std::int64_t> next{0}, done{0};
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<std::pair<std::int64_t, Error>> failure;  // the first failed item, by index
  auto work = [&] {
    Worker w(model_, settings_.segmentation);
    for (std::int64_t i; (i = next++) < total;) {
      const std::size_t c = static_cast<std::size_t>(i / n), k = static_cast<std::size_t>(i % n);
      auto r = run_one(cells[c], k, &w);
      std::lock_guard<std::mutex> lock(mutex);
      if (r.ok()) {
        results[c][k] = std::move(r.value());
      } else if (!failure || i < failure->first) {
        failure.emplace(i, r.error());
      }
      ++done;
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  {
    std::unique_lock<std::mutex> lock(mutex);
    for (std::int64_t seen = -1; seen < total;) {
      changed.wait_for(lock, std::chrono::seconds(1), [&] { return done.load() != seen; });
      seen = done.load();
      if (progress) progress(seen, total);
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) return failure->second;
  return results;
}

}  // namespace afeis::trials
