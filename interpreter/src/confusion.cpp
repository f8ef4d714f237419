#include "afeis/interpreter/confusion.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <tuple>

namespace afeis::interpreter {
namespace {

bool same_meaning(const GestureMeaning& x, const GestureMeaning& y) {
  if (x.system != y.system || x.fn != y.fn || x.param.has_value() != y.param.has_value()) return false;
  if (!x.param) return true;
  const ParamMeaning& p = *x.param;
  const ParamMeaning& q = *y.param;
  return p.is_digit == q.is_digit && (p.is_digit ? p.digit == q.digit : p.name == q.name);
}

}  // namespace

std::int64_t ConfusionMatrix::row_total(int truth) const {
  std::int64_t n = 0;
  for (int p = 0; p < classes(); ++p) n += at(truth, p);
  return n;
}

std::vector<ClassAccuracy> per_class(const ConfusionMatrix& m) {
  std::vector<ClassAccuracy> out;
  for (int t = 0; t < m.classes(); ++t) {
    ClassAccuracy c;
    c.gesture = m.names[static_cast<std::size_t>(t)];
    c.samples = m.row_total(t);
    if (c.samples == 0) continue;
    c.correct = m.at(t, t);
    for (int p = 0; p < m.classes(); ++p) {
      if (p != t && m.at(t, p) > c.wrong_count) {
        c.wrong_count = m.at(t, p);
        c.wrong = m.names[static_cast<std::size_t>(p)];
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ConfusedPair> confused_pairs(const ConfusionMatrix& m) {
  std::vector<ConfusedPair> out;
  for (int i = 0; i < m.classes(); ++i) {
    for (int j = i + 1; j < m.classes(); ++j) {
      if (i == m.reject || j == m.reject) continue;
      const std::int64_t ij = m.at(i, j), ji = m.at(j, i);
      if (ij + ji == 0) continue;
      ConfusedPair p;
      const bool i_first = ij >= ji;
      p.a = m.names[static_cast<std::size_t>(i_first ? i : j)];
      p.b = m.names[static_cast<std::size_t>(i_first ? j : i)];
      p.a_as_b = i_first ? ij : ji;
      p.b_as_a = i_first ? ji : ij;
      p.samples = m.row_total(i) + m.row_total(j);
      out.push_back(std::move(p));
    }
  }
  // Stable: equal pairs keep class order.
  std::stable_sort(out.begin(), out.end(), [](const ConfusedPair& x, const ConfusedPair& y) {
    return std::make_tuple(x.rate(), x.count()) > std::make_tuple(y.rate(), y.count());
  });
  return out;
}

std::vector<KeymapConflict> keymap_conflicts(const ConfusionMatrix& m, const KeymapSet& set, double threshold) {
  std::vector<KeymapConflict> out;
  for (const ConfusedPair& pair : confused_pairs(m)) {
    if (!(pair.rate() > threshold)) continue;
    for (const auto& [slot, keymap] : set.slots) {
      const GestureMeaning* a = keymap.find(pair.a);
      const GestureMeaning* b = keymap.find(pair.b);
      if (a == nullptr || b == nullptr || a->empty() || b->empty() || same_meaning(*a, *b)) continue;
      KeymapConflict c;
      c.pair = pair;
      c.slot = slot;
      c.file = std::filesystem::path(keymap.path).filename().string();
      c.meaning_a = describe(*a);
      c.meaning_b = describe(*b);
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::string percent(double share) {
  char buf[32];
  const double p = 100.0 * share;
  std::snprintf(buf, sizeof buf, p < 1.0 ? "%.2f %%" : "%.1f %%", p);
  return buf;
}

std::string KeymapConflict::str() const {
  return "warning: " + pair.a + " and " + pair.b + " are confused " + percent(pair.rate()) +
         " of the time and mean different things in slot " + std::to_string(slot) + " (" + file + ": \"" + pair.a +
         "\" = " + meaning_a + ", \"" + pair.b + "\" = " + meaning_b + ")";
}

}  // namespace afeis::interpreter
