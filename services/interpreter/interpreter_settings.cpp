#include "interpreter_settings.hpp"

#include <optional>

#include "afeis/common/config.hpp"
#include "afeis/common/journal.hpp"
#include "ids.hpp"

namespace afeis::services {

namespace ip = afeis::interpreter;

Flags interpreter_flags() {
  Flags flags("afeis interpreter", "[--config FILE] [--keymaps DIR] [FLAGS]",
              "The interpreter service: confirms gesture/frames into signals, parses them with the AFEIS grammar "
              "and the keymaps, checks each finished program against the target vehicle's capabilities and "
              "publishes it on vehicle/programs; afeis/signals and afeis/state show what it heard. Every signal "
              "is journalled in the state directory first, so a restart keeps the diver's functions, variables "
              "and keymap. Programs go to every vehicle ('*') unless the configuration's 'targets' names a "
              "variable whose value picks one vehicle of its list (docs/grammar.md, \"Addressing vehicles\"; "
              "docs/dds.md).");
  flags.value("config", "FILE", "YAML configuration (deploy/config/interpreter.yaml documents every key)")
      .value("id", "ID", "interpreter id (default: config 'id', else 'interpreter')")
      .value("keymaps", "DIR", "keymap set (default: config 'keymaps')")
      .value("vocabulary", "FILE", "gesture names the recognizer knows, checked against the keymaps")
      .value("state-dir", "DIR", "where the journal lives (default: config 'state_dir', else " + default_state_dir() + ")")
      .toggle("fresh", "forget the journal: start with nothing defined")
      .toggle("read-back", "read each statement back: it runs only after the keymap's CONFIRM gesture "
                           "(default: config 'read_back', else off; docs/confirmation.md)");
  return flags;
}

namespace {

Status read_confirmation(const Config& c, ip::ConfirmationConfig* cc) {
  AFEIS_TRY(conf, c.section("confirmation"));
  AFEIS_CHECK(conf->only({"mode", "min_confidence", "window_ms", "threshold", "edge_window_ms", "accept_support",
                          "release_support", "min_frames", "repeat_gap_ms", "weighted"}));
  AFEIS_TRY(mode, conf->text("mode", "edge"));
  auto m = ip::confirmation_mode_from_string(*mode);
  if (!m) return Error{conf->where("mode") + ": '" + *mode + "' is not edge or window"};
  cc->mode = *m;
  AFEIS_TRY(min_conf, conf->number("min_confidence", 0, 1, cc->min_confidence));
  AFEIS_TRY(window, conf->integer("window_ms", 1, 60000, cc->window_ms));
  AFEIS_TRY(threshold, conf->number("threshold", 0, 1, cc->threshold));
  AFEIS_TRY(edge_window, conf->integer("edge_window_ms", 1, 60000, cc->edge_window_ms));
  AFEIS_TRY(accept, conf->number("accept_support", 0, 1, cc->accept_support));
  AFEIS_TRY(release, conf->number("release_support", 0, 1, cc->release_support));
  AFEIS_TRY(min_frames, conf->integer("min_frames", 1, 1000, cc->min_frames));
  AFEIS_TRY(repeat_gap, conf->integer("repeat_gap_ms", 0, 60000, cc->repeat_gap_ms));
  AFEIS_TRY(weighted, conf->flag("weighted", cc->weight_by_confidence));
  cc->min_confidence = *min_conf;
  cc->window_ms = *window;
  cc->threshold = *threshold;
  cc->edge_window_ms = *edge_window;
  cc->accept_support = *accept;
  cc->release_support = *release;
  cc->min_frames = static_cast<int>(*min_frames);
  cc->repeat_gap_ms = *repeat_gap;
  cc->weight_by_confidence = *weighted;
  if (auto st = ip::validate(*cc); !st.ok()) return Error{c.file() + ": confirmation: " + st.message()};
  return Status::Ok();
}

Status read_limits(const Config& c, ip::Limits* limits) {
  AFEIS_TRY(l, c.section("limits"));
  AFEIS_CHECK(l->only({"max_commands", "max_steps", "max_signals", "max_depth"}));
  AFEIS_TRY(max_commands, l->integer("max_commands", 1, 10000, 10000));
  AFEIS_TRY(max_steps, l->integer("max_steps", 1, 100000000, 1000000));
  AFEIS_TRY(max_signals, l->integer("max_signals", 1, 100000, 1000));
  AFEIS_TRY(max_depth, l->integer("max_depth", 1, 1000, 100));
  limits->max_commands = *max_commands;
  limits->max_steps = *max_steps;
  limits->max_statement_signals = *max_signals;
  limits->max_depth = *max_depth;
  return Status::Ok();
}

Status read_targets(const Config& c, InterpreterSettings* s) {
  AFEIS_TRY(targets, c.section("targets"));
  AFEIS_CHECK(targets->only({"variable", "vehicles"}));
  AFEIS_TRY(variable, targets->integer("variable", -1, 1000000, -1));
  AFEIS_TRY(vehicles, targets->texts("vehicles"));
  s->target_variable = static_cast<int>(*variable);
  s->vehicles = *vehicles;
  for (const auto& v : s->vehicles) AFEIS_CHECK(check_id(v, targets->where("vehicles")));
  if (s->target_variable >= 0 && s->vehicles.empty()) {
    return Error{targets->where("vehicles") + ": a target variable needs the list of vehicles it numbers"};
  }
  return Status::Ok();
}

}  // namespace

Result<InterpreterSettings> read_interpreter_settings(const Flags& flags) {
  AFEIS_TRY(loaded, Config::load(flags.get("config").value_or("")));
  const Config& c = *loaded;
  AFEIS_CHECK(c.only({"id", "keymaps", "vocabulary", "state_dir", "confirmation", "timeout_s", "limits", "sources",
                      "targets", "merge_ms", "read_back"}));
  InterpreterSettings s;
  AFEIS_TRY(id, c.text("id", "interpreter"));
  AFEIS_TRY(keymaps, c.text("keymaps", ""));
  AFEIS_TRY(vocabulary, c.text("vocabulary", ""));
  AFEIS_TRY(state_dir, c.text("state_dir", default_state_dir()));
  AFEIS_TRY(timeout, c.number("timeout_s", 0, 3600, 30));
  AFEIS_TRY(merge, c.integer("merge_ms", 0, 10000, 500));
  AFEIS_TRY(read_back, c.flag("read_back", false));
  AFEIS_TRY(sources, c.texts("sources"));
  s.id = flags.get("id").value_or(*id);
  s.keymaps_dir = flags.get("keymaps").value_or(*keymaps);
  const std::string vocabulary_path = flags.get("vocabulary").value_or(*vocabulary);
  s.state_dir = flags.get("state-dir").value_or(*state_dir);
  s.fresh = flags.has("fresh");
  s.options.timeout_ms = static_cast<std::int64_t>(*timeout * 1000.0);
  s.options.read_back = flags.has("read-back") || *read_back;
  s.merge_ms = *merge;
  s.sources.insert(sources->begin(), sources->end());
  AFEIS_CHECK(check_id(s.id, flags.has("id") ? std::string("--id") : c.where("id")));
  for (const auto& source : s.sources) AFEIS_CHECK(check_id(source, c.where("sources")));
  AFEIS_CHECK(read_limits(c, &s.options.limits));
  AFEIS_CHECK(read_confirmation(c, &s.confirmation));
  AFEIS_CHECK(read_targets(c, &s));
  if (s.keymaps_dir.empty()) return Error{"no keymaps: give --keymaps DIR or 'keymaps:' in the configuration"};

  std::optional<std::vector<std::string>> names;
  if (!vocabulary_path.empty()) {
    AFEIS_TRY(v, ip::read_vocabulary(vocabulary_path));
    names = std::move(*v);
  }
  AFEIS_TRY(set, ip::load_keymap_set(s.keymaps_dir, names ? &*names : nullptr));
  s.keymaps = std::move(*set);
  if (s.options.read_back) {
    // A statement read back in a keymap without CONFIRM could only time out.
    for (const auto& [slot, keymap] : s.keymaps.slots) {
      if (keymap.gesture_for(ip::SystemSymbol::kConfirm).empty()) {
        return Error{(flags.has("read-back") ? std::string("--read-back") : c.where("read_back")) + ": keymap " +
                     std::to_string(slot) + " of " + s.keymaps_dir +
                     " binds no CONFIRM gesture, so a statement read back in it could never run"};
      }
    }
  }
  return s;
}

}  // namespace afeis::services
