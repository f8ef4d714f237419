#include "model_check.hpp"

#include <algorithm>

namespace afeis::app {

Result<double> confusion_threshold(const Flags& flags) {
  auto pct = flags.get_double("confusion-threshold", 0.0, 100.0);
  if (!pct.ok()) return pct.error();
  return *pct / 100.0;
}

std::size_t print_conflicts(std::ostream& out, const interpreter::ConfusionMatrix& m, double threshold,
                            const std::vector<interpreter::KeymapConflict>& conflicts) {
  // The two gestures with the fewest samples make the coarsest pair.
  std::vector<std::int64_t> sizes;
  for (const interpreter::ClassAccuracy& c : interpreter::per_class(m)) sizes.push_back(c.samples);
  std::sort(sizes.begin(), sizes.end());
  if (sizes.size() >= 2 && 1.0 / static_cast<double>(sizes[0] + sizes[1]) > threshold) {
    out << "note: one error in a pair of " << sizes[0] + sizes[1] << " samples is already "
        << interpreter::percent(1.0 / static_cast<double>(sizes[0] + sizes[1]))
        << ", above the threshold: more samples per gesture (--per-class) give rates to trust\n";
  }
  for (const interpreter::KeymapConflict& c : conflicts) out << c.str() << "\n";
  return conflicts.size();
}

}  // namespace afeis::app
