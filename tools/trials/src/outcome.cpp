// The failure classifier (outcome.hpp).
#include "afeis/trials/outcome.hpp"

#include <algorithm>

namespace afeis::trials {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kSuccess: return "success";
    case Outcome::kNoProgram: return "no_program";
    case Outcome::kWrongProgram: return "wrong_program";
    case Outcome::kExtraProgram: return "extra_program";
  }
  return "?";
}

Outcome classify(const std::vector<std::string>& expected, const std::vector<std::string>& sent) {
  if (sent == expected) return Outcome::kSuccess;
  for (const std::string& p : sent)
    if (std::find(expected.begin(), expected.end(), p) == expected.end()) return Outcome::kWrongProgram;
  // Every program sent is one of the task's: too few (none) or too many.
  return sent.size() <= expected.size() ? Outcome::kNoProgram : Outcome::kExtraProgram;
}

SignalErrors align_signals(const std::vector<std::string>& intended, const std::vector<std::string>& confirmed) {
  const std::size_t n = intended.size(), m = confirmed.size();
  // cost[i][j]: the fewest edits from intended[0, i) to confirmed[0, j).
  std::vector<std::vector<int>> cost(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) cost[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) cost[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int same = intended[i - 1] == confirmed[j - 1] ? 0 : 1;
      cost[i][j] = std::min({cost[i - 1][j - 1] + same, cost[i - 1][j] + 1, cost[i][j - 1] + 1});
    }
  }
  SignalErrors e;
  std::size_t i = n, j = m;
  while (i > 0 || j > 0) {
    if (i > 0 && j > 0 && cost[i][j] == cost[i - 1][j - 1] + (intended[i - 1] == confirmed[j - 1] ? 0 : 1)) {
      if (intended[i - 1] != confirmed[j - 1]) ++e.wrong;
      --i;
      --j;
    } else if (i > 0 && cost[i][j] == cost[i - 1][j] + 1) {
      ++e.missed;
      --i;
    } else {
      ++e.extra;
      --j;
    }
  }
  return e;
}

}  // namespace afeis::trials
