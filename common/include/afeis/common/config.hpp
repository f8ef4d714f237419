// A service's YAML configuration. Every value is read through here so that
// an error names the file, the line and the key
// (`interpreter.yaml:7: confirmation.mode: 'edgy' is not edge or window`),
// and a key the service does not know is an error, not silently ignored.
#pragma once

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"

namespace YAML {
class Node;
}

namespace afeis {

class Config {
 public:
  // An empty path gives an empty configuration (every key its default).
  static Result<Config> load(const std::string& path);
  // From YAML text, for tests; `name` stands for the file in messages.
  static Result<Config> parse(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  Result<std::string> text(const std::string& key, const std::string& fallback) const;
  Result<double> number(const std::string& key, double lo, double hi, double fallback) const;
  Result<std::int64_t> integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                               std::int64_t fallback) const;
  Result<bool> flag(const std::string& key, bool fallback) const;
  Result<std::vector<std::string>> texts(const std::string& key) const;  // a list; absent: empty
  // A nested mapping (absent: empty).
  Result<Config> section(const std::string& key) const;
  // Fails on the first key not in `known`.
  Status only(const std::set<std::string>& known) const;

  // "file:line: prefix.key" for a message about `key`.
  std::string where(const std::string& key) const;
  const std::string& file() const { return file_; }

 private:
  Config() = default;
  std::string file_;
  std::string prefix_;  // "confirmation." inside a section
  std::shared_ptr<YAML::Node> node_;
};

}  // namespace afeis
