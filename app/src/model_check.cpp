#include "model_check.hpp"

namespace afeis::app {

Result<double> confusion_threshold(const Flags& flags) {
  auto pct = flags.get_double("confusion-threshold", 0.0, 100.0);
  if (!pct.ok()) return pct.error();
  return *pct / 100.0;
}

std::size_t print_conflicts(std::ostream& out, const std::vector<interpreter::KeymapConflict>& conflicts) {
  for (const interpreter::KeymapConflict& c : conflicts) out << c.str() << "\n";
  return conflicts.size();
}

}  // namespace afeis::app
