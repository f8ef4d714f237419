// afeis keymap check DIR [--vocabulary FILE] [--model FILE]: every problem of
// a keymap set, and with a model the gesture pairs it confuses that the set
// gives different meanings.
#include <cstdint>
#include <iostream>
#include <optional>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/interpreter/confusion.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "commands.hpp"
#include "afeis/common/flags.hpp"
#include "model_check.hpp"

namespace afeis::app {

namespace cnn = afeis::cnn;
namespace ki = afeis::interpreter;

static int run_keymap_check(const std::vector<std::string>& args) {
  Flags flags("afeis keymap check",
              "DIR [--vocabulary FILE]\n"
              "       [--model FILE [--per-class N] [--seed S] [--confusion-threshold PCT] [--strict]]",
              "Validates the keymap set in DIR (files N.ini or N-name.ini; N is the slot that\n"
              "SET N loads) and prints every problem as file:line: message. With --model, also\n"
              "measures the model on synthetic frames (as afeis eval --data synthetic) and warns\n"
              "about each gesture pair it confuses more than the threshold that a keymap gives\n"
              "different meanings in one slot; the model's classes serve as the vocabulary\n"
              "unless --vocabulary is given. Exit 0 when the set is sound (warnings or not;\n"
              "with --strict a warning exits 1), 1 when it has problems, 2 for bad flags or\n"
              "when DIR, a file in it, the vocabulary or the model cannot be read.");
  flags.value("vocabulary", "FILE", "gesture names the recognizer knows, one per line")
      .value("model", "FILE", "also check the model's confusions against the set (shipped: models/gestures.afm)")
      .value("per-class", "N", "with --model: synthetic frames per gesture", "200")
      .value("seed", "S", "with --model: synthetic draws", kEvalSeed)
      .value("confusion-threshold", "PCT", "with --model: warn above this share of a pair's samples [%]",
             kConfusionThreshold)
      .value("threads", "N", "with --model: threads; 0: every core", "0")
      .toggle("strict", "with --model: a warning fails the check (exit 1)")
      .positionals("DIR", 1);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto per_class = flags.get_int("per-class", 1, 100000);
  if (!per_class.ok()) return flags.usage_error(per_class.error().message);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  if (!seed.ok()) return flags.usage_error(seed.error().message);
  auto threads = flags.get_int("threads", 0, 256);
  if (!threads.ok()) return flags.usage_error(threads.error().message);
  auto threshold = confusion_threshold(flags);
  if (!threshold.ok()) return flags.usage_error(threshold.error().message);
  std::vector<std::string> vocabulary;
  if (flags.has("vocabulary")) {
    auto v = ki::read_vocabulary(*flags.get("vocabulary"));
    if (!v.ok()) return flags.usage_error(v.error().message);
    vocabulary = std::move(v.value());
  }
  // The model's classes first (they are the vocabulary when none is given);
  // its frames are rendered only for a set that could be read whole.
  const std::optional<std::string> model_path = flags.get("model");
  if (model_path) {
    auto m = cnn::load_model(*model_path);
    if (!m.ok()) return flags.usage_error("--model " + m.error().message);
    if (!flags.has("vocabulary")) {
      vocabulary = m->class_names;
      if (cnn::reject_class_of(vocabulary) >= 0) vocabulary.pop_back();
    }
  }
  const bool with_vocabulary = flags.has("vocabulary") || model_path.has_value();
  const std::string& dir = flags.args()[0];
  std::vector<ki::Diagnostic> problems;
  ki::KeymapSet set = ki::read_keymap_set(dir, with_vocabulary ? &vocabulary : nullptr, &problems);
  bool unreadable = false;
  for (const ki::Diagnostic& d : problems) {
    std::cout << d.str() << "\n";
    unreadable = unreadable || d.unreadable;
  }
  std::size_t warnings = 0;
  if (model_path && !unreadable) {
    auto model = measure_confusion(*model_path, "synthetic", static_cast<int>(*per_class),
                                   static_cast<std::uint64_t>(*seed), static_cast<int>(*threads));
    if (!model.ok()) {
      std::cerr << "afeis keymap check: --model " << model.error().message << "\n";
      return kExitFailed;
    }
    std::cout << "model " << model->model_path << ": accuracy " << ki::percent(model->accuracy) << " on "
              << model->samples << " synthetic frames\n";
    warnings =
        print_conflicts(std::cout, model->matrix, *threshold, ki::keymap_conflicts(model->matrix, set, *threshold));
  }
  if (!problems.empty()) {
    std::cout << dir << ": " << problems.size() << (problems.size() == 1 ? " problem" : " problems");
    if (warnings > 0) std::cout << ", " << warnings << (warnings == 1 ? " warning" : " warnings");
    std::cout << "\n";
    // A file that could not be read is a bad input, like a bad flag: the set
    // was not checked whole.
    return unreadable ? kExitUsage : kExitFailed;
  }
  std::cout << dir << ": ok, " << set.slots.size() << (set.slots.size() == 1 ? " keymap" : " keymaps")
            << " (slots";
  for (const auto& [slot, km] : set.slots) std::cout << " " << slot;
  std::cout << ")";
  if (model_path) {
    std::cout << "; " << warnings << (warnings == 1 ? " warning" : " warnings") << ": gesture pairs confused more than "
              << ki::percent(*threshold) << " of the time with different meanings in one slot";
  }
  std::cout << "\n";
  return warnings > 0 && flags.has("strict") ? kExitFailed : kExitOk;
}

int run_keymap(const std::vector<std::string>& args) {
  return run_tool("afeis keymap", "Keymap tools.",
                  {{"check", "validate a keymap set: DIR [--vocabulary FILE] [--model FILE]", run_keymap_check}}, args);
}

}  // namespace afeis::app
