// Keymap variants for the field trials (docs/field-trials.md): the paper's
// three columns of "Interaction Result associated with Empty Gesture
// Definitions", made from a task's keymap set at run time.
//
// A gesture's FN slot is empty when it has neither a [system] binding nor an
// [fn] meaning in a file; its PARAM slot when it has neither a [system]
// binding nor a [param] meaning (the paper counts a grammar signal as
// defined in both). Counted over the vocabulary, so 50 of each.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "afeis/common/result.hpp"
#include "afeis/interpreter/keymap.hpp"

namespace afeis::trials {

enum class Variant {
  kMinimal,  // as few gestures defined as possible: the task's own, the five
             // required grammar signals, ABORT and UNDO; every other slot empty
  kTen,      // exactly 10 FN and 10 PARAM slots empty, every other one filled
  kNone,     // every slot has a meaning
};
inline constexpr Variant kAllVariants[] = {Variant::kMinimal, Variant::kTen, Variant::kNone};

// "minimal", "ten", "none".
const char* variant_name(Variant v);
std::optional<Variant> variant_from_string(const std::string& s);

struct EmptySlots {
  int fn = 0;
  int param = 0;
};
// The empty FN and PARAM slots of `keymap` over `vocabulary`.
EmptySlots count_empty(const interpreter::Keymap& keymap, const std::vector<std::string>& vocabulary);

// One keymap as INI text that parse_keymap reads back to the same meanings;
// every vocabulary gesture without a meaning is written with an empty value.
std::string keymap_to_ini(const interpreter::Keymap& keymap, const std::vector<std::string>& vocabulary);

// The files {name "N.ini", text} of variant `v` of `base`, where `used` are
// the gestures the task signs (they keep their meanings in every variant).
// Filled slots take meanings the base set already has: [fn] cycles through
// its commands, [param] through its parameter values (digits, then names),
// each in vocabulary order of the gestures that have them. `ten` keeps empty
// the gestures the base leaves empty on purpose first (vocabulary order),
// then unused ones; fails when fewer than 10 slots can be emptied. Each file
// passes the keymap checker (the result is built and checked).
Result<std::vector<std::pair<std::string, std::string>>> variant_files(
    const interpreter::KeymapSet& base, Variant v, const std::vector<std::string>& used,
    const std::vector<std::string>& vocabulary);

// variant_files(), built into a set over `vocabulary`.
Result<interpreter::KeymapSet> make_variant(const interpreter::KeymapSet& base, Variant v,
                                            const std::vector<std::string>& used,
                                            const std::vector<std::string>& vocabulary);

}  // namespace afeis::trials
