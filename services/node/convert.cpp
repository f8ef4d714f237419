#include "convert.hpp"

#include "afeis/interpreter/interpreter.hpp"

namespace afeis::services {

void to_msg(const interpreter::Program& program, std::vector<msg::Command>* out) {
  out->clear();
  out->reserve(program.size());
  for (const auto& c : program) {
    msg::Command m;
    m.name(c.name);
    for (const auto& a : c.args) {
      msg::Argument arg;
      arg.is_number(a.is_number);
      arg.number(a.number);
      arg.name(a.name);
      m.args().push_back(arg);
    }
    out->push_back(std::move(m));
  }
}

interpreter::Program from_msg(const std::vector<msg::Command>& commands) {
  interpreter::Program p;
  p.reserve(commands.size());
  for (const auto& m : commands) {
    interpreter::Command c;
    c.name = m.name().to_string();
    for (const auto& a : m.args()) {
      c.args.push_back(a.is_number() ? interpreter::Value::of(a.number())
                                     : interpreter::Value::of(a.name().to_string()));
    }
    p.push_back(std::move(c));
  }
  return p;
}

void to_msg(const vehicle::Capabilities& capabilities, msg::VehicleCapabilities* out) {
  out->kind(capabilities.kind);
  out->commands().clear();
  for (const auto& c : capabilities.commands) {
    msg::CommandSpec m;
    m.name(c.name);
    m.min_args(static_cast<uint16_t>(c.min_args));
    m.max_args(static_cast<uint16_t>(c.max_args));
    m.description(c.description);
    for (const auto& a : c.args) {
      msg::ArgumentSpec s;
      s.unit(a.unit);
      s.min(a.min);
      s.max(a.max);
      for (const auto& n : a.names) s.names().push_back(n);
      m.args().push_back(std::move(s));
    }
    out->commands().push_back(std::move(m));
  }
}

vehicle::Capabilities from_msg(const msg::VehicleCapabilities& capabilities) {
  vehicle::Capabilities out;
  out.kind = capabilities.kind().to_string();
  for (const auto& m : capabilities.commands()) {
    vehicle::CommandSpec c;
    c.name = m.name().to_string();
    c.min_args = m.min_args();
    c.max_args = m.max_args();
    c.description = m.description().to_string();
    for (const auto& s : m.args()) {
      vehicle::ArgumentSpec a;
      a.unit = s.unit().to_string();
      a.min = s.min();
      a.max = s.max();
      for (const auto& n : s.names()) a.names.push_back(n.to_string());
      c.args.push_back(std::move(a));
    }
    out.commands.push_back(std::move(c));
  }
  return out;
}

std::string describe(const interpreter::Command& command) {
  std::string s = command.name;
  for (const auto& a : command.args) {
    s += ' ';
    s += a.is_number ? interpreter::json_number(a.number) : a.name;
  }
  return s;
}

std::string describe(const interpreter::Program& program) {
  std::string s;
  for (const auto& c : program) {
    if (!s.empty()) s += "; ";
    s += describe(c);
  }
  return s.empty() ? "(empty)" : s;
}

msg::Disposition to_msg(interpreter::Disposition d) {
  switch (d) {
    case interpreter::Disposition::kAccepted: return msg::DISPOSITION_ACCEPTED;
    case interpreter::Disposition::kIgnored: return msg::DISPOSITION_IGNORED;
    case interpreter::Disposition::kUndone: return msg::DISPOSITION_UNDONE;
    case interpreter::Disposition::kAborted: return msg::DISPOSITION_ABORTED;
    case interpreter::Disposition::kRejected: return msg::DISPOSITION_REJECTED;
  }
  return msg::DISPOSITION_IGNORED;
}

interpreter::Disposition from_msg(msg::Disposition d) {
  switch (d) {
    case msg::DISPOSITION_ACCEPTED: return interpreter::Disposition::kAccepted;
    case msg::DISPOSITION_IGNORED: return interpreter::Disposition::kIgnored;
    case msg::DISPOSITION_UNDONE: return interpreter::Disposition::kUndone;
    case msg::DISPOSITION_ABORTED: return interpreter::Disposition::kAborted;
    case msg::DISPOSITION_REJECTED: return interpreter::Disposition::kRejected;
  }
  return interpreter::Disposition::kIgnored;
}

msg::AckKind to_msg(AckKind kind) {
  switch (kind) {
    case AckKind::kAccepted: return msg::ACK_ACCEPTED;
    case AckKind::kRejected: return msg::ACK_REJECTED;
    case AckKind::kCompleted: return msg::ACK_COMPLETED;
    case AckKind::kAborted: return msg::ACK_ABORTED;
    case AckKind::kFeedback: return msg::ACK_FEEDBACK;
  }
  return msg::ACK_FEEDBACK;
}

AckKind from_msg(msg::AckKind kind) {
  switch (kind) {
    case msg::ACK_ACCEPTED: return AckKind::kAccepted;
    case msg::ACK_REJECTED: return AckKind::kRejected;
    case msg::ACK_COMPLETED: return AckKind::kCompleted;
    case msg::ACK_ABORTED: return AckKind::kAborted;
    case msg::ACK_FEEDBACK: return AckKind::kFeedback;
  }
  return AckKind::kFeedback;
}

msg::VehicleMode to_msg(VehicleMode mode) {
  switch (mode) {
    case VehicleMode::kIdle: return msg::MODE_IDLE;
    case VehicleMode::kExecuting: return msg::MODE_EXECUTING;
    case VehicleMode::kHolding: return msg::MODE_HOLDING;
    case VehicleMode::kFault: return msg::MODE_FAULT;
  }
  return msg::MODE_FAULT;
}

}  // namespace afeis::services
