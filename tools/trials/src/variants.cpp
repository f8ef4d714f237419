// Keymap variants: empty every slot the task does not need, keep ten empty,
// or fill them all (variants.hpp, docs/field-trials.md).
#include "afeis/trials/variants.hpp"

#include <algorithm>
#include <set>

namespace afeis::trials {

namespace ki = afeis::interpreter;

namespace {

constexpr int kTenEmpty = 10;

constexpr ki::SystemSymbol kRequired[] = {ki::SystemSymbol::kBegin, ki::SystemSymbol::kEnd,
                                          ki::SystemSymbol::kCall, ki::SystemSymbol::kCmdSep,
                                          ki::SystemSymbol::kParamSep};

bool has_system(const ki::Keymap& k, const std::string& g) {
  const ki::GestureMeaning* m = k.find(g);
  return m != nullptr && m->system != 0;
}
bool fn_empty(const ki::Keymap& k, const std::string& g) {
  const ki::GestureMeaning* m = k.find(g);
  return m == nullptr || (m->system == 0 && !m->fn);
}
bool param_empty(const ki::Keymap& k, const std::string& g) {
  const ki::GestureMeaning* m = k.find(g);
  return m == nullptr || (m->system == 0 && !m->param);
}

void unbind(ki::Keymap* k, ki::SystemSymbol s) {
  std::string& g = k->system[static_cast<int>(s)];
  if (g.empty()) return;
  auto it = k->gestures.find(g);
  if (it != k->gestures.end()) it->second.system &= ~(1u << static_cast<int>(s));
  g.clear();
}

std::string param_text(const ki::ParamMeaning& p) { return p.is_digit ? std::to_string(p.digit) : p.name; }

// The gestures of `from` in the order of `preference`, then the rest of `from` in its order.
std::vector<std::string> preferring(const std::vector<std::string>& from, const std::vector<std::string>& preference) {
  std::vector<std::string> out;
  auto add = [&out](const std::string& g) {
    if (std::find(out.begin(), out.end(), g) == out.end()) out.push_back(g);
  };
  for (const std::string& g : preference)
    if (std::find(from.begin(), from.end(), g) != from.end()) add(g);
  for (const std::string& g : from) add(g);
  return out;
}

// Makes exactly kTenEmpty gestures of `empty` (the slot's empty gestures in
// vocabulary order) stay empty, emptying `removable` ones (in order) if too
// few are; returns the kept ones and fills `fill` with the rest.
Result<std::vector<std::string>> choose_ten(const std::vector<std::string>& empty,
                                            const std::vector<std::string>& preference,
                                            const std::vector<std::string>& removable, const char* what,
                                            const std::string& file, std::vector<std::string>* fill,
                                            std::vector<std::string>* to_empty) {
  std::vector<std::string> order = preferring(empty, preference);
  std::vector<std::string> keep(order.begin(), order.begin() + std::min<std::size_t>(order.size(), kTenEmpty));
  fill->assign(order.begin() + static_cast<std::ptrdiff_t>(keep.size()), order.end());
  for (const std::string& g : removable) {
    if (keep.size() >= static_cast<std::size_t>(kTenEmpty)) break;
    keep.push_back(g);
    to_empty->push_back(g);
  }
  if (keep.size() < static_cast<std::size_t>(kTenEmpty)) {
    return Error{file + ": cannot leave 10 " + what + " slots empty: only " + std::to_string(keep.size()) +
                 " are empty or not needed by the task"};
  }
  return keep;
}

Result<ki::Keymap> variant_of(const ki::Keymap& base, Variant v, const std::set<std::string>& used,
                              const std::vector<std::string>& vocabulary) {
  ki::Keymap k = base;
  const std::string file = std::to_string(base.slot) + ".ini";
  auto meaning = [&k](const std::string& g) -> ki::GestureMeaning& { return k.gestures[g]; };
  if (v == Variant::kMinimal) {
    for (int i = 0; i < ki::kSystemSymbolCount; ++i) {
      const auto s = static_cast<ki::SystemSymbol>(i);
      const bool required = std::find(std::begin(kRequired), std::end(kRequired), s) != std::end(kRequired);
      const bool safety = s == ki::SystemSymbol::kAbort || s == ki::SystemSymbol::kUndo ||
                          s == ki::SystemSymbol::kConfirm;
      if (!required && !safety && used.count(k.gesture_for(s)) == 0) unbind(&k, s);
    }
    for (auto& [g, m] : k.gestures) {
      if (used.count(g) > 0) continue;
      m.fn.reset();
      m.param.reset();
    }
    return k;
  }
  // The meanings a filled slot takes, cycled: the set's own commands and values.
  std::vector<std::string> commands;
  std::vector<ki::ParamMeaning> digits, names;
  for (const std::string& g : vocabulary) {
    const ki::GestureMeaning* m = base.find(g);
    if (m == nullptr) continue;
    if (m->fn && std::find(commands.begin(), commands.end(), *m->fn) == commands.end()) commands.push_back(*m->fn);
    if (m->param) {
      auto& list = m->param->is_digit ? digits : names;
      const bool seen = std::any_of(list.begin(), list.end(),
                                    [&](const ki::ParamMeaning& p) { return param_text(p) == param_text(*m->param); });
      if (!seen) list.push_back(*m->param);
    }
  }
  std::vector<ki::ParamMeaning> params = digits;
  params.insert(params.end(), names.begin(), names.end());
  if (commands.empty() || params.empty()) {
    return Error{file + ": has no [fn] command or no [param] value to fill empty slots with"};
  }
  std::vector<std::string> fn_slots, param_slots, on_purpose, fn_removable, param_removable;
  for (const std::string& g : vocabulary) {
    if (fn_empty(k, g)) fn_slots.push_back(g);
    if (param_empty(k, g)) param_slots.push_back(g);
    const ki::GestureMeaning* m = k.find(g);
    if (m != nullptr && m->empty()) on_purpose.push_back(g);
    if (used.count(g) == 0 && !has_system(k, g)) {
      if (m != nullptr && m->fn) fn_removable.push_back(g);
      if (m != nullptr && m->param) param_removable.push_back(g);
    }
  }
  std::vector<std::string> fn_fill = fn_slots, param_fill = param_slots;
  if (v == Variant::kTen) {
    std::vector<std::string> fn_drop, param_drop;
    AFEIS_TRY(fn_keep, choose_ten(fn_slots, on_purpose, fn_removable, "FN", file, &fn_fill, &fn_drop));
    // The same gestures empty in both, where they can be: a wholly empty gesture.
    std::vector<std::string> param_pref = *fn_keep;
    param_pref.insert(param_pref.end(), on_purpose.begin(), on_purpose.end());
    AFEIS_TRY(param_keep, choose_ten(param_slots, param_pref, param_removable, "PARAM", file, &param_fill, &param_drop));
    for (const std::string& g : fn_drop) meaning(g).fn.reset();
    for (const std::string& g : param_drop) meaning(g).param.reset();
  }
  std::size_t next = 0;
  for (const std::string& g : fn_fill) meaning(g).fn = commands[next++ % commands.size()];
  next = 0;
  for (const std::string& g : param_fill) meaning(g).param = params[next++ % params.size()];
  return k;
}

}  // namespace

const char* variant_name(Variant v) {
  switch (v) {
    case Variant::kMinimal: return "minimal";
    case Variant::kTen: return "ten";
    case Variant::kNone: return "none";
  }
  return "?";
}

std::optional<Variant> variant_from_string(const std::string& s) {
  for (Variant v : kAllVariants)
    if (s == variant_name(v)) return v;
  return std::nullopt;
}

EmptySlots count_empty(const ki::Keymap& keymap, const std::vector<std::string>& vocabulary) {
  EmptySlots e;
  for (const std::string& g : vocabulary) {
    e.fn += fn_empty(keymap, g) ? 1 : 0;
    e.param += param_empty(keymap, g) ? 1 : 0;
  }
  return e;
}

std::string keymap_to_ini(const ki::Keymap& keymap, const std::vector<std::string>& vocabulary) {
  std::string out = "; slot " + std::to_string(keymap.slot) + ", made by afeis trials from " + keymap.path + "\n[system]\n";
  for (int i = 0; i < ki::kSystemSymbolCount; ++i) {
    const std::string& g = keymap.system[static_cast<std::size_t>(i)];
    if (!g.empty()) out += std::string(ki::to_string(static_cast<ki::SystemSymbol>(i))) + "=" + g + "\n";
  }
  std::string fn = "\n[fn]\n", param = "\n[param]\n", none = "\n; no meaning\n[fn]\n";
  for (const std::string& g : vocabulary) {
    const ki::GestureMeaning* m = keymap.find(g);
    if (m != nullptr && m->system != 0) continue;
    if (m == nullptr || m->empty()) none += g + "=\n";
    if (m != nullptr && m->fn) fn += g + "=" + *m->fn + "\n";
    if (m != nullptr && m->param) param += g + "=" + param_text(*m->param) + "\n";
  }
  return out + fn + param + none;
}

Result<std::vector<std::pair<std::string, std::string>>> variant_files(const ki::KeymapSet& base, Variant v,
                                                                       const std::vector<std::string>& used,
                                                                       const std::vector<std::string>& vocabulary) {
  const std::set<std::string> used_set(used.begin(), used.end());
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [slot, keymap] : base.slots) {
    AFEIS_TRY(k, variant_of(keymap, v, used_set, vocabulary));
    files.emplace_back(std::to_string(slot) + ".ini", keymap_to_ini(*k, vocabulary));
  }
  return files;
}

Result<ki::KeymapSet> make_variant(const ki::KeymapSet& base, Variant v, const std::vector<std::string>& used,
                                   const std::vector<std::string>& vocabulary) {
  AFEIS_TRY(files, variant_files(base, v, used, vocabulary));
  std::vector<ki::Diagnostic> problems;
  ki::KeymapSet set = ki::build_keymap_set(*files, &vocabulary, &problems);
  if (!problems.empty()) {
    std::string message = std::string("the '") + variant_name(v) + "' variant has problems:";
    for (const ki::Diagnostic& d : problems) message += "\n  " + d.str();
    return Error{message};
  }
  return set;
}

}  // namespace afeis::trials
