// What became of one field-trial interaction: the programs that reached the
// "vehicle" against the task's, and the confirmed signals against the ones
// the diver meant to sign (docs/field-trials.md, "Failures").
#pragma once

#include <string>
#include <vector>

namespace afeis::trials {

enum class Outcome {
  kSuccess,       // exactly the task's programs, in order, and nothing else
  kNoProgram,     // fewer programs than the task's, every one of them the task's
  kWrongProgram,  // a program the task does not have was sent
  kExtraProgram,  // the task's programs and more of them (one sent twice)
};
inline constexpr int kOutcomes = 4;
// "success", "no_program", "wrong_program", "extra_program".
const char* outcome_name(Outcome o);

// Programs compared as `to_json(event)` strings (the golden files' expect lines).
Outcome classify(const std::vector<std::string>& expected, const std::vector<std::string>& sent);

// Per-signal differences between the signals meant and those confirmed: the
// fewest edits (a minimal edit-distance alignment) that turn `intended` into
// `confirmed`. Each edit is one missed signal (meant, not confirmed), one
// extra (confirmed, not meant) or one wrong gesture (confirmed in its place
// as another); among alignments of equal cost, substitutions are preferred.
struct SignalErrors {
  int missed = 0;
  int extra = 0;
  int wrong = 0;
  int total() const { return missed + extra + wrong; }
};
SignalErrors align_signals(const std::vector<std::string>& intended, const std::vector<std::string>& confirmed);

}  // namespace afeis::trials
