// The field trials' pieces without frames: the keymap variants (empty slots
// counted per variant, on the field set and on the paper's), the failure
// classifier on hand-made programs and signal sequences, and the diver's plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/trials/diver.hpp"
#include "afeis/trials/outcome.hpp"
#include "afeis/trials/trials.hpp"
#include "afeis/trials/variants.hpp"

namespace afeis::trials {
namespace {

namespace ki = afeis::interpreter;

const std::string kRoot = AFEIS_SOURCE_DIR;

std::vector<std::string> vocabulary() {
  auto v = ki::read_vocabulary(kRoot + "/keymaps/vocabulary.txt");
  EXPECT_TRUE(v.ok()) << v.error().message;
  return v.ok() ? v.value() : std::vector<std::string>{};
}

ki::KeymapSet load(const std::string& dir, const std::vector<std::string>& vocab) {
  auto set = ki::load_keymap_set(kRoot + "/" + dir, &vocab);
  EXPECT_TRUE(set.ok()) << set.error().message;
  return set.ok() ? set.value() : ki::KeymapSet{};
}

std::vector<std::string> words(const std::string& text) { return ki::split_signals(text); }

// Whether `part` is `whole` with some items left out.
bool is_subsequence(const std::vector<std::string>& part, const std::vector<std::string>& whole) {
  std::size_t i = 0;
  for (const std::string& w : whole)
    if (i < part.size() && part[i] == w) ++i;
  return i == part.size();
}

TEST(TrialVariants, FieldKeymapEmptySlotsPerVariant) {
  const auto vocab = vocabulary();
  ASSERT_EQ(vocab.size(), 50u);
  const ki::KeymapSet field = load("keymaps/field", vocab);
  // 13 gestures bound to grammar symbols (CONFIRM on ok), 15 commands, 12 parameter values.
  const EmptySlots base = count_empty(*field.slot(0), vocab);
  EXPECT_EQ(base.fn, 50 - 13 - 15);
  EXPECT_EQ(base.param, 50 - 13 - 12);
  const auto task1 = words("A 1 A thumb_down 1 D l_shape B");
  auto minimal = make_variant(field, Variant::kMinimal, task1, vocab);
  ASSERT_TRUE(minimal.ok()) << minimal.error().message;
  // A B C D E, ABORT (palm), UNDO (claw) and CONFIRM (ok) stay; commands
  // thumb_down and l_shape; digit 1.
  EXPECT_EQ(count_empty(*minimal->slot(0), vocab).fn, 50 - 8 - 2);
  EXPECT_EQ(count_empty(*minimal->slot(0), vocab).param, 50 - 8 - 1);
  EXPECT_EQ(minimal->slot(0)->gesture_for(ki::SystemSymbol::kConfirm), "ok");
  EXPECT_EQ(minimal->slot(0)->gesture_for(ki::SystemSymbol::kDot), "");
  EXPECT_EQ(minimal->slot(0)->gesture_for(ki::SystemSymbol::kUndo), "claw");
  auto ten = make_variant(field, Variant::kTen, task1, vocab);
  ASSERT_TRUE(ten.ok()) << ten.error().message;
  EXPECT_EQ(count_empty(*ten->slot(0), vocab).fn, 10);
  EXPECT_EQ(count_empty(*ten->slot(0), vocab).param, 10);
  // The ten kept empty are the set's own ten empty gestures, none filled.
  for (const char* g : {"fist", "tulip"}) {
    EXPECT_TRUE(ten->slot(0)->find(g) == nullptr || ten->slot(0)->find(g)->empty()) << g;
  }
  EXPECT_TRUE(ten->slot(0)->find("5")->fn.has_value()) << "a digit gesture filled with a command";
  auto none = make_variant(field, Variant::kNone, task1, vocab);
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_EQ(count_empty(*none->slot(0), vocab).fn, 0);
  EXPECT_EQ(count_empty(*none->slot(0), vocab).param, 0);
  // A digit gesture gets a command too, a command gesture a value; the task's own meanings stay.
  EXPECT_TRUE(none->slot(0)->find("5")->fn.has_value());
  EXPECT_TRUE(none->slot(0)->find("point_up")->param.has_value());
  EXPECT_EQ(*none->slot(0)->find("thumb_down")->fn, "DOWN");
}

TEST(TrialVariants, EveryVariantStillProgramsTheTask) {
  const auto vocab = vocabulary();
  const ki::KeymapSet field = load("keymaps/field", vocab);
  const auto task4 = words("A 1 A A 3 A cup B D point_up 2 D l_shape D shaka B");
  for (Variant v : kAllVariants) {
    auto set = make_variant(field, v, task4, vocab);
    ASSERT_TRUE(set.ok()) << set.error().message;
    ki::Interpreter interp(std::move(set.value()));
    std::vector<std::string> programs;
    for (const std::string& g : task4)
      for (const ki::Event& e : interp.feed(g).events)
        if (e.kind == ki::Event::Kind::kProgram) programs.push_back(ki::to_json(e));
    ASSERT_EQ(programs.size(), 1u) << variant_name(v);
    EXPECT_NE(programs[0].find("\"CIRCLE\""), std::string::npos) << variant_name(v);
    EXPECT_NE(programs[0].find("{\"name\":\"FORWARD\",\"args\":[2]}"), std::string::npos) << variant_name(v);
  }
}

TEST(TrialVariants, PaperKeymapBothSlots) {
  const auto vocab = vocabulary();
  const ki::KeymapSet paper = load("keymaps/paper", vocab);
  ASSERT_EQ(paper.slots.size(), 2u);
  // Five grammar gestures, commands on 0 1 2, digits 0 1 2 3, in each slot.
  EXPECT_EQ(count_empty(*paper.slot(1), vocab).fn, 50 - 5 - 3);
  EXPECT_EQ(count_empty(*paper.slot(1), vocab).param, 50 - 5 - 4);
  const auto used = words("A 1 A 0 2 B");
  auto minimal = make_variant(paper, Variant::kMinimal, used, vocab);
  ASSERT_TRUE(minimal.ok()) << minimal.error().message;
  for (int slot : {0, 1}) {
    EXPECT_EQ(count_empty(*minimal->slot(slot), vocab).fn, 50 - 5 - 3) << slot;
    EXPECT_EQ(count_empty(*minimal->slot(slot), vocab).param, 50 - 5 - 3) << slot;  // digit 3 emptied
  }
  for (Variant v : {Variant::kTen, Variant::kNone}) {
    auto set = make_variant(paper, v, used, vocab);
    ASSERT_TRUE(set.ok()) << set.error().message;
    const int want = v == Variant::kTen ? 10 : 0;
    for (int slot : {0, 1}) {
      EXPECT_EQ(count_empty(*set->slot(slot), vocab).fn, want) << variant_name(v) << " slot " << slot;
      EXPECT_EQ(count_empty(*set->slot(slot), vocab).param, want) << variant_name(v) << " slot " << slot;
    }
    // Filled from the file's own meanings: slot 1's commands are UP, DOWN, SNAPSHOT.
    const ki::GestureMeaning* filled = set->slot(1)->find("tulip");
    ASSERT_NE(filled, nullptr);
    ASSERT_TRUE(filled->fn.has_value());
    EXPECT_TRUE(*filled->fn == "UP" || *filled->fn == "DOWN" || *filled->fn == "SNAPSHOT") << *filled->fn;
  }
}

TEST(TrialVariants, TenFailsWhenTooFewSlotsCanBeEmptied) {
  // 45 of 50 gestures are signed by the task and hold meanings: only 5 can be empty.
  std::string ini = "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n[fn]\n";
  const auto vocab = vocabulary();
  std::vector<std::string> used{"A", "B", "C", "D", "E"};
  for (std::size_t i = 5; i < vocab.size(); ++i) {
    ini += vocab[i] + "=FORWARD\n";
    used.push_back(vocab[i]);
  }
  ini += "[param]\n" + vocab[5] + "=0\n";
  std::vector<ki::Diagnostic> problems;
  const ki::KeymapSet set = ki::build_keymap_set({{"0.ini", ini}}, &vocab, &problems);
  ASSERT_TRUE(problems.empty()) << problems.front().str();
  auto ten = make_variant(set, Variant::kTen, used, vocab);
  ASSERT_FALSE(ten.ok());
  EXPECT_NE(ten.error().message.find("0.ini: cannot leave 10 FN slots empty"), std::string::npos)
      << ten.error().message;
  EXPECT_EQ(variant_from_string("foo"), std::nullopt);
  EXPECT_EQ(variant_from_string("ten"), Variant::kTen);
}

TEST(TrialOutcome, ProgramsClassified) {
  const std::string a = "{\"kind\":\"program\",\"commands\":[{\"name\":\"DOWN\",\"args\":[1]}]}";
  const std::string b = "{\"kind\":\"program\",\"commands\":[{\"name\":\"DOWN\",\"args\":[3]}]}";
  EXPECT_EQ(classify({a}, {a}), Outcome::kSuccess);
  EXPECT_EQ(classify({a}, {}), Outcome::kNoProgram);
  EXPECT_EQ(classify({a}, {b}), Outcome::kWrongProgram);
  EXPECT_EQ(classify({a}, {a, b}), Outcome::kWrongProgram);  // a different one sent is the worst
  EXPECT_EQ(classify({a}, {a, a}), Outcome::kExtraProgram);
  EXPECT_STREQ(outcome_name(Outcome::kWrongProgram), "wrong_program");
}

TEST(TrialOutcome, SignalsAligned) {
  const auto meant = words("A 1 A thumb_down 1 D l_shape B");
  EXPECT_EQ(align_signals(meant, meant).total(), 0);
  // The first sign lost.
  SignalErrors e = align_signals(meant, words("1 A thumb_down 1 D l_shape B"));
  EXPECT_EQ(e.missed, 1);
  EXPECT_EQ(e.total(), 1);
  // A transient shape confirmed between two signs.
  e = align_signals(meant, words("A 1 A fist thumb_down 1 D l_shape B"));
  EXPECT_EQ(e.extra, 1);
  EXPECT_EQ(e.total(), 1);
  // 1 read as D.
  e = align_signals(meant, words("A 1 A thumb_down D D l_shape B"));
  EXPECT_EQ(e.wrong, 1);
  EXPECT_EQ(e.total(), 1);
  // Nothing confirmed; everything extra.
  e = align_signals(meant, {});
  EXPECT_EQ(e.missed, 8);
  e = align_signals({}, words("A B"));
  EXPECT_EQ(e.extra, 2);
  // One of each: A missed, fist extra, l_shape read as cup.
  e = align_signals(meant, words("1 A thumb_down fist 1 D cup B"));
  EXPECT_EQ(e.missed, 1);
  EXPECT_EQ(e.extra, 1);
  EXPECT_EQ(e.wrong, 1);
}

TEST(TrialDiver, PlanIsSeededAndMeansTheTask) {
  const auto vocab = vocabulary();
  const ki::KeymapSet field = load("keymaps/field", vocab);
  auto task = find_task(kRoot + "/tests/interpreter/golden", 8);
  ASSERT_TRUE(task.ok()) << task.error().message;
  ASSERT_EQ(task->statements.size(), 2u);
  ASSERT_EQ(task->expected_programs.size(), 1u);
  DiverModel diver;
  int undos = 0, aborts = 0;
  for (std::uint64_t i = 0; i < 200; ++i) {
    const Performance p = plan_interaction(*task, field, diver, 7, i);
    const Performance again = plan_interaction(*task, field, diver, 7, i);
    ASSERT_EQ(p.intended, again.intended);
    ASSERT_EQ(p.script.steps.size(), again.script.steps.size());
    // Whatever the diver did, what they meant programs the task.
    ki::Interpreter interp(field);
    std::vector<std::string> programs;
    for (const std::string& g : p.intended)
      for (const ki::Event& e : interp.feed(g).events)
        if (e.kind == ki::Event::Kind::kProgram) programs.push_back(ki::to_json(e));
    EXPECT_EQ(programs, task->expected_programs) << i;
    // The script signs what is meant: its gestures minus the passing shapes.
    std::vector<std::string> signed_;
    for (const auto& s : p.script.steps)
      if (s.gesture_index >= 0) signed_.push_back(s.gesture);
    EXPECT_TRUE(is_subsequence(p.intended, signed_)) << i;
    undos += p.undo;
    aborts += p.abort;
  }
  // About 15 % and 10 % of 200.
  EXPECT_GT(undos, 10);
  EXPECT_LT(undos, 60);
  EXPECT_GT(aborts, 5);
  EXPECT_LT(aborts, 45);
  EXPECT_NE(plan_interaction(*task, field, diver, 7, 0).script.duration_s(),
            plan_interaction(*task, field, diver, 8, 0).script.duration_s());
}

TEST(TrialDiver, NextSignCorrectsWhatTheDisplayShows) {
  const Roles roles{"claw", "palm", "ok"};
  const auto meant = words("A 1 A l_shape B");
  auto shown = [](const std::string& pending, bool awaiting = false) {
    Display d;
    d.pending = words(pending);
    d.awaiting = awaiting;
    return d;
  };
  EXPECT_EQ(next_sign(meant, shown(""), roles), "A");
  EXPECT_EQ(next_sign(meant, shown("A 1"), roles), "A");
  EXPECT_EQ(next_sign(meant, shown("A 1 7"), roles), "claw") << "an extra signal";
  EXPECT_EQ(next_sign(meant, shown("A 7 A"), roles), "claw") << "a wrong one, signs after it";
  EXPECT_EQ(next_sign(meant, shown("A 1 A l_shape B", true), roles), "ok") << "read back as meant";
  EXPECT_EQ(next_sign(meant, shown("A 1 A B", true), roles), "claw") << "read back cut short";
  EXPECT_EQ(next_sign(meant, shown("A 1 A l_shape B"), roles), "") << "all in, nothing to confirm";
}

// The field keymaps, golden task `number`, and a diver who always looks: what
// the closed-loop diver's tests start from.
ki::KeymapSet field_keymaps() { return load("keymaps/field", vocabulary()); }
Result<Task> golden_task(int number) { return find_task(kRoot + "/tests/interpreter/golden", number); }
DiverModel watching_diver() {
  DiverModel model;
  model.look_away_probability = 0.0;
  return model;
}

// Feeds the diver's new signs to `in` as if each was confirmed at once, and
// shows the result as the trials runner does.
void take_all(const ClosedLoopDiver& diver, std::size_t* fed, ki::Interpreter* in, Display* shown) {
  for (; *fed < diver.signed_signs().size(); ++*fed) {
    std::vector<std::string> before;
    for (const ki::Signal& s : in->pending()) before.push_back(s.gesture);
    shown->taken.push_back(diver.signed_signs()[*fed]);
    for (const ki::Event& e : in->feed(diver.signed_signs()[*fed]).events) {
      if (e.kind == ki::Event::Kind::kAbort) ++shown->dropped;
      if (e.kind == ki::Event::Kind::kProgram || e.kind == ki::Event::Kind::kDefine) {
        ++shown->completed;
        shown->last_completed = before;
      }
    }
    shown->pending.clear();
    for (const ki::Signal& s : in->pending()) shown->pending.push_back(s.gesture);
    shown->awaiting = in->awaiting_confirmation();
  }
}

TEST(TrialDiver, ClosedLoopSignsEachStatementAndConfirmsIt) {
  const ki::KeymapSet field = field_keymaps();
  auto task = golden_task(8);
  ASSERT_TRUE(task.ok()) << task.error().message;
  DiverModel model = watching_diver();
  int aborts = 0;
  std::vector<std::string> without_log;
  for (std::uint64_t run = 0; run < 80; ++run) {
    const std::uint64_t i = run / 2;
    const bool reads_log = run % 2 == 1;
    ClosedLoopDiver diver(*task, field, model, 3, i, true, reads_log);
    ki::InterpreterOptions o;
    o.read_back = true;
    ki::Interpreter in(field, o);
    Display shown;
    std::size_t fed = 0;
    std::vector<std::string> programs;
    while (!diver.finished()) {
      take_all(diver, &fed, &in, &shown);
      diver.act(shown);
      ASSERT_LT(diver.end_s(), 300.0) << i;
    }
    take_all(diver, &fed, &in, &shown);
    EXPECT_EQ(shown.completed, 2) << i << ": the definition and the call, each confirmed";
    EXPECT_TRUE(std::count(diver.signed_signs().begin(), diver.signed_signs().end(), "ok") == 2) << i;
    // Every sign taken at once: the task's signals, a slip and its UNDO, an
    // ABORTed start, and a CONFIRM per statement; nothing repeated.
    std::vector<std::string> made = diver.signed_signs();
    made.erase(std::remove(made.begin(), made.end(), "ok"), made.end());
    EXPECT_TRUE(is_subsequence(task->signals(), made)) << i;
    EXPECT_EQ(std::count(made.begin(), made.end(), "palm"), diver.abort ? 1 : 0) << i;
    if (!diver.abort) {
      EXPECT_EQ(made.size(), task->signals().size() + (diver.undo ? 2u : 0u)) << i;
    }
    // Every sign taken at once: the display's log changes nothing.
    if (reads_log) {
      EXPECT_EQ(diver.signed_signs(), without_log) << i;
    }
    without_log = diver.signed_signs();
    aborts += diver.abort;
  }
  EXPECT_GT(aborts, 0);
}

// A system that never takes an UNDO: the diver's corrections all fail.
TEST(TrialDiver, TwoFailedCorrectionsAbortAndSignTheStatementAgain) {
  const ki::KeymapSet field = field_keymaps();
  auto task = golden_task(1);
  ASSERT_TRUE(task.ok()) << task.error().message;
  const Roles roles = roles_of(*field.slot(0));
  const std::vector<std::string> meant = task->statements.at(0);
  for (int restart_after : {2, 0}) {
    DiverModel model = watching_diver();
    model.undo_probability = 1.0;  // a slip, which needs an UNDO
    model.abort_probability = 0.0;
    model.restart_after = restart_after;
    ClosedLoopDiver diver(*task, field, model, 3, 0, true);
    ASSERT_TRUE(diver.undo);
    ki::InterpreterOptions o;
    o.read_back = true;
    ki::Interpreter in(field, o);
    Display shown;
    std::size_t fed = 0;
    while (!diver.finished()) {
      for (; fed < diver.signed_signs().size(); ++fed) {
        if (diver.signed_signs()[fed] == roles.undo) continue;  // not taken
        for (const ki::Event& e : in.feed(diver.signed_signs()[fed]).events) {
          if (e.kind == ki::Event::Kind::kAbort) ++shown.dropped;
          if (e.kind == ki::Event::Kind::kProgram) ++shown.completed, shown.last_completed = meant;
        }
        shown.pending.clear();
        for (const ki::Signal& s : in.pending()) shown.pending.push_back(s.gesture);
        shown.awaiting = in.awaiting_confirmation();
      }
      diver.act(shown);
    }
    const std::vector<std::string>& made = diver.signed_signs();
    const auto undos = std::count(made.begin(), made.end(), roles.undo);
    if (restart_after == 2) {
      // The UNDO made, made again, then ABORT; then the statement whole
      // from its start, without the slip, and confirmed.
      EXPECT_EQ(undos, 2);
      const auto abort = std::find(made.begin(), made.end(), roles.abort);
      ASSERT_NE(abort, made.end());
      EXPECT_EQ(std::vector<std::string>(abort - 2, abort), std::vector<std::string>(2, roles.undo));
      std::vector<std::string> again(abort + 1, made.end());
      std::vector<std::string> expected = meant;
      expected.push_back(roles.confirm);
      EXPECT_EQ(again, expected);
      EXPECT_EQ(shown.completed, 1);
    } else {
      // Never restarting: UNDO after UNDO until the diver gives up.
      EXPECT_EQ(std::count(made.begin(), made.end(), roles.abort), 0);
      EXPECT_GT(undos, 2);
      EXPECT_EQ(shown.completed, 0);
    }
  }
}

// A sign taken late, after the diver made it again: without the display's
// log the diver takes the late change for the sign held and goes on; with
// it, the diver holds the sign on until the log shows that one.
TEST(TrialDiver, WithTheLogALateSignIsNotTakenForTheOneHeld) {
  const ki::KeymapSet field = field_keymaps();
  auto task = golden_task(1);
  ASSERT_TRUE(task.ok()) << task.error().message;
  DiverModel model = watching_diver();
  model.undo_probability = 0.0;
  model.abort_probability = 0.0;
  for (bool reads_log : {true, false}) {
    SCOPED_TRACE(reads_log ? "with the log" : "without the log");
    ClosedLoopDiver diver(*task, field, model, 3, 0, true, reads_log);
    const auto& made = diver.signed_signs();
    Display shown;
    diver.act(shown);
    ASSERT_EQ(made, words("A"));
    shown.pending = shown.taken = words("A");
    diver.act(shown);
    ASSERT_EQ(made, words("A 1"));
    // The 1 not taken: held on, then made again.
    for (int looks = 0; made.size() == 2 && looks < 50; ++looks) diver.act(shown);
    ASSERT_EQ(made, words("A 1 1"));
    // Now the first 1 shows.
    shown.pending = shown.taken = words("A 1");
    diver.act(shown);
    if (!reads_log) {
      EXPECT_EQ(made, words("A 1 1 A")) << "the late 1 taken for the one held";
      continue;
    }
    EXPECT_EQ(made, words("A 1 1")) << "the 1 held is not in the log yet";
    // The second 1 in the log (ignored): the one held was seen taken.
    shown.taken = words("A 1 1");
    diver.act(shown);
    EXPECT_EQ(made, words("A 1 1 A"));
  }
}

TEST(TrialTasks, BadTaskFilesNamed) {
  EXPECT_FALSE(find_task(kRoot + "/tests/interpreter/golden", 9).ok());
  auto missing = find_task(kRoot + "/no-such-folder", 1);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no-such-folder"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace afeis::trials
