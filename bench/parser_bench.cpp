// Signals per second of the interpreter against the length of one statement
// (BEGIN 1 DO FORWARD ; FORWARD ; ... END, from 100 to 1 000 000 signals),
// plain and with an UNDO after every command signal: the rate should be
// flat, since the parser is incremental. Run: build/bench/parser_bench
// (items_per_second is signals/s; compare each length with the 100 one).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"

namespace {

namespace ki = afeis::interpreter;

const ki::KeymapSet& field() {
  static const ki::KeymapSet set = [] {
    auto s = ki::load_keymap_set(std::string(AFEIS_SOURCE_DIR) + "/keymaps/field");
    return s.ok() ? s.value() : ki::KeymapSet{};
  }();
  return set;
}

ki::InterpreterOptions unlimited() {
  ki::InterpreterOptions o;
  o.limits.max_statement_signals = 2000000;
  o.limits.max_commands = 1000000;
  o.limits.max_steps = 10000000;
  o.timeout_ms = 0;
  return o;
}

// One statement of state.range(0) signals: A 1 A, then point_up D pairs, B.
std::vector<std::string> statement(std::int64_t signals, bool with_undo) {
  std::vector<std::string> out = {"A", "1", "A"};
  while (static_cast<std::int64_t>(out.size()) + 2 < signals) {
    if (with_undo && out.size() + 4 < static_cast<std::size_t>(signals)) {
      out.push_back("point_down");
      out.push_back("claw");  // UNDO
    }
    out.push_back("point_up");
    out.push_back("D");
  }
  out.push_back("point_up");
  out.push_back("B");
  return out;
}

void run(benchmark::State& state, bool with_undo) {
  const std::vector<std::string> signals = statement(state.range(0), with_undo);
  for (auto _ : state) {
    ki::Interpreter in(field(), unlimited());
    std::size_t events = 0;
    for (const std::string& g : signals) events += in.feed(g).events.size();
    if (events != 1) state.SkipWithError("the statement did not complete");
    benchmark::DoNotOptimize(events);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(signals.size()));
}

void BM_OneStatement(benchmark::State& state) { run(state, false); }
void BM_OneStatementWithUndos(benchmark::State& state) { run(state, true); }

BENCHMARK(BM_OneStatement)->RangeMultiplier(10)->Range(100, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OneStatementWithUndos)->RangeMultiplier(10)->Range(100, 1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
