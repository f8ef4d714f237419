// What a gesture can be read as, given one keymap.
#include "afeis/interpreter/lexer.hpp"

#include "afeis/common/text_file.hpp"

namespace afeis::interpreter {

const char* to_string(SymbolKind k) {
  switch (k) {
    case SymbolKind::kBegin: return "BEGIN";
    case SymbolKind::kEnd: return "END";
    case SymbolKind::kCall: return "CALL";
    case SymbolKind::kCmdSep: return "CMD_SEP";
    case SymbolKind::kParamSep: return "PARAM_SEP";
    case SymbolKind::kDef: return "DEF";
    case SymbolKind::kSet: return "SET";
    case SymbolKind::kDo: return "DO";
    case SymbolKind::kNeg: return "NEG";
    case SymbolKind::kDot: return "DOT";
    case SymbolKind::kMathOp: return "math operator";
    case SymbolKind::kDigit: return "digit";
    case SymbolKind::kParam: return "PARAM";
    case SymbolKind::kFn: return "command";
  }
  return "?";
}

bool matches(const GestureMeaning& m, SymbolKind k) {
  using S = SystemSymbol;
  switch (k) {
    case SymbolKind::kBegin: return m.has(S::kBegin);
    case SymbolKind::kEnd: return m.has(S::kEnd);
    case SymbolKind::kCall: return m.has(S::kCall);
    case SymbolKind::kCmdSep: return m.has(S::kCmdSep);
    case SymbolKind::kParamSep: return m.has(S::kParamSep);
    // <def> ::= DEF | BEGIN, and the same for <set> and <do>.
    case SymbolKind::kDef: return m.has(S::kDef) || m.has(S::kBegin);
    case SymbolKind::kSet: return m.has(S::kSet) || m.has(S::kBegin);
    case SymbolKind::kDo: return m.has(S::kDo) || m.has(S::kBegin);
    case SymbolKind::kNeg: return m.has(S::kNeg);
    case SymbolKind::kDot: return m.has(S::kDot);
    case SymbolKind::kMathOp:
      return m.has(S::kAdd) || m.has(S::kSub) || m.has(S::kMul) || m.has(S::kDiv);
    case SymbolKind::kDigit: return m.param && m.param->is_digit;
    case SymbolKind::kParam: return m.param && !m.param->is_digit;
    case SymbolKind::kFn: return m.fn.has_value();
  }
  return false;
}

std::vector<std::string> gestures_for(const Keymap& keymap, SymbolKind k) {
  std::vector<std::string> out;
  for (const auto& [gesture, meaning] : keymap.gestures) {  // std::map: sorted
    if (matches(meaning, k)) out.push_back(gesture);
  }
  return out;
}

std::string describe(const Keymap& keymap, const std::string& gesture) {
  const GestureMeaning* m = keymap.find(gesture);
  // The name came from a recognizer or a file: escaped and cut, whatever its bytes.
  const std::string name = quote_input(gesture);
  if (m == nullptr || m->empty()) return name + " (no meaning)";
  std::string parts;
  auto add = [&parts](const std::string& p) { parts += (parts.empty() ? "" : " / ") + p; };
  for (int s = 0; s < kSystemSymbolCount; ++s) {
    if (m->has(static_cast<SystemSymbol>(s))) add(to_string(static_cast<SystemSymbol>(s)));
  }
  if (m->fn) add(*m->fn);
  if (m->param) add(m->param->is_digit ? "digit " + std::to_string(m->param->digit) : m->param->name);
  return name + " (" + parts + ")";
}

}  // namespace afeis::interpreter
