// A service's YAML configuration. Every value is read through here so that
// an error names the file, the line and the key
// (`interpreter.yaml:7: confirmation.mode: 'edgy' is not edge or window`),
// and a key the service does not know is an error, not silently ignored.
#pragma once

#include <cstddef>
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
  // Fails on a file that does not open or does not read, on a path that is
  // not a regular file (a directory, a FIFO, a device: refused at once,
  // never waited on), and as parse().
  static Result<Config> load(const std::string& path);
  // From YAML text, for tests; `name` stands for the file in messages. Fails
  // on YAML syntax, a top level that is not a mapping, and a key given twice
  // or written as a list or mapping (the same checks as section() and items()).
  static Result<Config> parse(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;  // present with a value (`key:` alone is absent)
  Result<std::string> text(const std::string& key, const std::string& fallback) const;
  Result<double> number(const std::string& key, double lo, double hi, double fallback) const;
  Result<std::int64_t> integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                               std::int64_t fallback) const;
  Result<bool> flag(const std::string& key, bool fallback) const;
  Result<std::vector<std::string>> texts(const std::string& key) const;  // a list; absent: empty
  // A nested mapping (absent: empty). Fails on a value that is not a
  // mapping, or one that gives a key twice.
  Result<Config> section(const std::string& key) const;
  // A list of mappings (absent: empty), entry N named `key[N]` in messages
  // (`services[0].run`, N from 0). Fails on a value that is not a list, or an
  // entry that is not a mapping or gives a key twice.
  Result<std::vector<Config>> items(const std::string& key) const;
  // The keys of this mapping in file order, those without a value too, for
  // a mapping of names the reader does not know beforehand (`env:`). Empty
  // when there is none.
  std::vector<std::string> keys() const;
  // Fails on the first key not in `known`.
  Status only(const std::set<std::string>& known) const;

  // "file:line: prefix.key" for a message about `key`: the key's own line,
  // or this mapping's when the key is absent.
  std::string where(const std::string& key) const;
  // "file:line: prefix.key[index]" for a message about entry `index` of the
  // list `key`, on that entry's line; where(key) when `key` holds no such entry.
  std::string where(const std::string& key, std::size_t index) const;
  // "file:line: prefix" for a message about this mapping as a whole
  // ("file:line" at the top level, "file:4: services[1]" for an item).
  std::string where() const;
  const std::string& file() const { return file_; }

 private:
  Config() = default;
  std::string line() const;  // this mapping's line, "?" when unknown
  std::string file_;
  std::string prefix_;  // "confirmation." inside a section, "services[1]." in an item
  int line_ = 0;        // the line to name when YAML gives none (1 for an empty document)
  std::shared_ptr<YAML::Node> node_;
};

}  // namespace afeis
