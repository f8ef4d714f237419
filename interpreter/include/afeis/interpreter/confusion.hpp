// A recognizer's confusion matrix read against a keymap set: accuracy per
// gesture, the most confused pairs, and the pairs that the keymaps give
// different meanings in one slot while the model mixes them up (`afeis eval
// --keymaps`, `afeis keymap check --model`; docs/recognition.md, "Checking a
// model before the dive"). Standard library only: the matrix is plain counts,
// so this needs no CNN.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afeis/interpreter/keymap.hpp"

namespace afeis::interpreter {

// Counts of (true class, answered class) over a set of labelled samples.
struct ConfusionMatrix {
  std::vector<std::string> names;    // the classes, in row and column order
  std::vector<std::int64_t> counts;  // names.size()² counts, row = true, column = answered
  // A class that is no gesture (a model's reject class, `unknown`), or -1.
  // Its answers are errors of the gesture asked, never one side of a pair.
  int reject = -1;

  int classes() const { return static_cast<int>(names.size()); }
  std::int64_t at(int truth, int answer) const {
    return counts[static_cast<std::size_t>(truth) * names.size() + static_cast<std::size_t>(answer)];
  }
  // Samples whose true class is `truth`.
  std::int64_t row_total(int truth) const;
};

// One class's samples and what they were answered.
struct ClassAccuracy {
  std::string gesture;
  std::int64_t samples = 0;
  std::int64_t correct = 0;
  std::string wrong;             // the most common wrong answer ("" when none)
  std::int64_t wrong_count = 0;  // how often it was given

  double correct_share() const { return samples ? static_cast<double>(correct) / static_cast<double>(samples) : 0.0; }
};

// Every class that has samples, in class order.
std::vector<ClassAccuracy> per_class(const ConfusionMatrix& m);

// Two gestures mistaken for each other, counted both ways.
struct ConfusedPair {
  std::string a, b;           // a is the one mistaken more often (a_as_b >= b_as_a)
  std::int64_t a_as_b = 0, b_as_a = 0;
  std::int64_t samples = 0;   // samples of a and of b together

  std::int64_t count() const { return a_as_b + b_as_a; }
  // The share of the pair's samples answered as the other one of the pair.
  double rate() const { return samples ? static_cast<double>(count()) / static_cast<double>(samples) : 0.0; }
};

// Every pair of gestures confused at least once, the reject class left out,
// most confused (by rate, then count) first; ties in class order.
std::vector<ConfusedPair> confused_pairs(const ConfusionMatrix& m);

// A confused pair that means different things in one keymap of a set.
struct KeymapConflict {
  ConfusedPair pair;
  int slot = 0;
  std::string file;                  // the keymap file's name, without its directory
  std::string meaning_a, meaning_b;  // describe() of each gesture's meanings in that file

  // warning: ok and 0 are confused 2.1 % of the time and mean different
  // things in slot 0 (0.ini: "ok" = CMD_SEP, "0" = digit 0)
  std::string str() const;
};

// The pairs confused more than `threshold` (a share: 0.01 is 1 %) of the
// time that some slot of `set` gives two different meanings: each gesture has
// a meaning there (a gesture the file does not name, or names with empty
// values, is ignored by the interpreter: mistaking a word for it loses a
// signal, it does not change one) and the two meanings are not the same
// (system symbols, [fn] command and [param] value compared together). One
// entry per pair and slot: most confused first, then by slot.
std::vector<KeymapConflict> keymap_conflicts(const ConfusionMatrix& m, const KeymapSet& set, double threshold);

// A share as a person reads it: "2.1 %", under 1 % with two decimals
// ("0.25 %").
std::string percent(double share);

}  // namespace afeis::interpreter
