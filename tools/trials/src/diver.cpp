// The diver's moves around a sign, and the diver who decides each next sign
// from what the display shows (diver.hpp).
#include "afeis/trials/diver.hpp"

#include <algorithm>
#include <cmath>

#include "afeis/trials/trials.hpp"

namespace afeis::trials {

namespace ki = afeis::interpreter;
namespace sy = afeis::synth;

namespace {

double draw(sy::Rng& r, const Between& b) { return r.uniform(b.lo, b.hi); }

// An index into `count` (> 0) items from a uniform draw u in [0, 1).
std::size_t pick(double u, std::size_t count) {
  return std::min(count - 1, static_cast<std::size_t>(u * static_cast<double>(count)));
}

std::vector<std::string> prefix(const std::vector<std::string>& v, std::size_t n) {
  return {v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(n, v.size()))};
}

// Whether `a` and `b` have the same kind of meaning in `k` (a command, or a
// digit, or a named value) and no grammar symbol: a plausible slip.
bool same_kind(const ki::Keymap& k, const std::string& a, const std::string& b) {
  const ki::GestureMeaning* ma = k.find(a);
  const ki::GestureMeaning* mb = k.find(b);
  if (ma == nullptr || mb == nullptr || ma->system != 0 || mb->system != 0) return false;
  if (ma->fn && mb->fn && !ma->param) return true;
  return ma->param && mb->param && ma->param->is_digit == mb->param->is_digit && !ma->fn == !mb->fn;
}

}  // namespace

std::vector<std::string> slip_candidates(const ki::Keymap& k, const std::string& g) {
  std::vector<std::string> out;
  for (const auto& [other, m] : k.gestures)
    if (other != g && same_kind(k, g, other)) out.push_back(other);
  return out;
}

DiverStart draw_start(sy::Rng& r, const DiverModel& d, std::uint64_t seed, int task, std::uint64_t index) {
  DiverStart s;
  s.hold = draw(r, d.hold_s);
  s.move = draw(r, d.transition_s);
  s.options.seed = sy::hash_words(seed, static_cast<std::uint64_t>(task), index);
  s.options.hidden_probability = draw(r, d.hidden_probability);
  const double sway = draw(r, d.sway);
  s.options.sway_position *= sway;
  s.options.sway_rotation_deg *= sway;
  s.options.sway_distance *= sway;
  return s;
}

std::optional<Slip> plan_slip(const std::vector<std::vector<std::string>>& statements, const ki::Keymap& k,
                              double where, double which) {
  std::vector<std::pair<std::size_t, std::size_t>> places;
  for (std::size_t s = 0; s < statements.size(); ++s)
    for (std::size_t j = 0; j < statements[s].size(); ++j) {
      const ki::GestureMeaning* m = k.find(statements[s][j]);
      if (m != nullptr && m->system == 0 && (m->fn || m->param)) places.emplace_back(s, j);
    }
  if (places.empty()) return std::nullopt;
  const auto [s, j] = places[pick(where, places.size())];
  const std::vector<std::string> wrong = slip_candidates(k, statements[s][j]);
  if (wrong.empty()) return std::nullopt;
  return Slip{s, j, wrong[pick(which, wrong.size())]};
}

Roles roles_of(const ki::Keymap& k) {
  return Roles{k.gesture_for(ki::SystemSymbol::kUndo), k.gesture_for(ki::SystemSymbol::kAbort),
               k.gesture_for(ki::SystemSymbol::kConfirm)};
}

std::string next_sign(const std::vector<std::string>& meant, const Display& shown, const Roles& roles) {
  std::size_t p = 0;
  while (p < shown.pending.size() && p < meant.size() && shown.pending[p] == meant[p]) ++p;
  if (shown.pending.size() > p) return roles.undo;  // something not meant is in
  if (shown.awaiting) return p == meant.size() ? roles.confirm : roles.undo;  // read back: mine, or cut short
  return p < meant.size() ? meant[p] : "";
}

sy::ScriptStep script_step(const std::string& g, double hold, double move) {
  sy::ScriptStep s;
  s.gesture = g;
  s.gesture_index = g == "-" ? -1 : sy::gesture_index(g).value_or(-1);
  s.hold_s = std::clamp(hold, 0.01, 60.0);
  s.transition_s = std::clamp(move, 0.0, 10.0);
  return s;
}

double append_sign(sy::Rng& r, const DiverModel& d, double hold, double move, const std::string& g,
                   bool after_sign, std::vector<sy::ScriptStep>* steps, std::vector<Disturbance>* disturbances) {
  const auto& table = sy::gesture_table();
  if (after_sign) {
    const bool hesitate = r.bernoulli(d.hesitation_probability);
    const double pause = draw(r, d.hesitation_s);
    const bool lowered = r.bernoulli(0.5);
    const bool through = r.bernoulli(d.through_probability);
    const double through_hold = draw(r, d.through_s);
    const std::size_t other = r.choice(table.size());
    if (hesitate && lowered) steps->push_back(script_step("-", pause, 0.0));
    if (hesitate && !lowered) steps->back().hold_s += pause;
    if (through && !(hesitate && lowered)) {
      const std::string& o = table[other].name;
      if (o != g && o != steps->back().gesture) steps->push_back(script_step(o, through_hold, move * 0.5));
    }
  }
  const double sign_hold = hold * draw(r, d.hold_jitter), sign_move = move * draw(r, d.transition_jitter);
  steps->push_back(script_step(g, sign_hold, sign_move));
  const int at = static_cast<int>(steps->size()) - 1;
  for (int kind = 0; kind < 2; ++kind) {
    const bool edge = kind == 0;
    const bool happens = r.bernoulli(edge ? d.edge_probability : d.occlusion_probability);
    Disturbance dist;
    dist.kind = edge ? Disturbance::Kind::kEdge : Disturbance::Kind::kOcclusion;
    dist.step = at;
    dist.length_s = std::min(sign_hold, draw(r, edge ? d.edge_s : d.occlusion_s));
    dist.t0_s = r.uniform(0.0, sign_hold - dist.length_s);
    dist.amount = edge ? draw(r, d.edge_x) * (r.bernoulli(0.5) ? 1.0 : -1.0) : draw(r, d.occlusion);
    if (happens) disturbances->push_back(dist);
  }
  return sign_hold;
}

ClosedLoopDiver::ClosedLoopDiver(const Task& task, const ki::KeymapSet& keymaps, const DiverModel& d,
                                 std::uint64_t seed, std::uint64_t index, bool read_back, bool reads_log)
    : d_(d), statements_(task.statements), read_back_(read_back), reads_log_(reads_log) {
  // The same first draws as plan_interaction: the same pace, water and sway
  // as the diver without feedback of this interaction.
  r_ = sy::Rng::for_item(seed, sy::hash_words(static_cast<std::uint64_t>(task.number), index), 11);
  const DiverStart start = draw_start(r_, d, seed, task.number, index);
  hold_ = start.hold;
  move_ = start.move;
  options_ = start.options;
  const ki::Keymap* k = keymaps.slot(0);
  if (k != nullptr) roles_ = roles_of(*k);
  const bool want_undo = r_.bernoulli(d.undo_probability);
  const double undo_at = r_.uniform(), undo_which = r_.uniform();
  const bool want_abort = r_.bernoulli(d.abort_probability);
  const double abort_statement = r_.uniform(), abort_at = r_.uniform();
  if (want_undo && !roles_.undo.empty() && k != nullptr) {
    // A slip: a sign with the meaning of another of the same kind (slot 0).
    if (const auto slip = plan_slip(statements_, *k, undo_at, undo_which)) {
      slip_statement_ = static_cast<int>(slip->statement);
      slip_at_ = static_cast<int>(slip->at);
      slip_sign_ = slip->wrong;
      undo = true;
    }
  }
  if (want_abort && !roles_.abort.empty()) {
    const std::size_t s = pick(abort_statement, statements_.size());
    if (statements_[s].size() >= 2) {
      abort_statement_ = static_cast<int>(s);
      abort_cut_ = 1 + static_cast<int>(pick(abort_at, statements_[s].size() - 1));
      abort = true;
    }
  }
  reaction_base_ = draw(r_, d.reaction_s);
  patience_s_ = draw(r_, d.patience_s);
  reaction_s_ = reaction_base_;
  double planned = d.lead_in_s + d.lead_out_s;
  for (const auto& st : statements_) planned += d.between_statements_s + static_cast<double>(st.size()) * (hold_ + move_);
  give_up_s_ = 3.0 * planned + d.give_up_s;
  if (r_.bernoulli(d.second_hand_probability)) {
    Disturbance dist;
    dist.kind = Disturbance::Kind::kSecondHand;
    dist.length_s = draw(r_, d.second_hand_s);
    dist.t0_s = r_.uniform(d.lead_in_s, std::max(d.lead_in_s, planned - dist.length_s));
    dist.amount = r_.bernoulli(0.5) ? 1.6 : -1.6;
    dist.gesture = static_cast<int>(r_.choice(sy::gesture_table().size()));
    dist.share = draw(r_, d.second_hand_share);
    disturbances_.push_back(dist);
  }
  script_.name = "task " + std::to_string(task.number) + " interaction " + std::to_string(index) + " (closed loop)";
  lower(d.lead_in_s);
}

double ClosedLoopDiver::closer_at(double t_s) const {
  auto it = std::upper_bound(closer_.begin(), closer_.end(), t_s,
                             [](double t, const std::pair<double, double>& c) { return t < c.first; });
  return (it - 1)->second;
}

void ClosedLoopDiver::sign(const std::string& g) {
  const bool after = !script_.steps.empty() && script_.steps.back().gesture != "-";
  append_sign(r_, d_, hold_, move_, g, after, &script_.steps, &disturbances_);
  signed_.push_back(g);
  if (reads_log_) unseen_.emplace_back(signed_.size() - 1, g);
  waited_s_ = 0.0;
  end_s_ = script_.duration_s();
}

void ClosedLoopDiver::lower(double seconds) {
  script_.steps.push_back(script_step("-", seconds, 0.0));
  in_statement_ = false;
  end_s_ = script_.duration_s();
}

void ClosedLoopDiver::finish() {
  lower(d_.lead_out_s);
  finished_ = true;
}

void ClosedLoopDiver::note(const Display& seen, const std::string& what) {
  if (!trace) return;
  std::string line = "diver saw";
  for (const std::string& g : seen.pending) line += " " + g;
  if (seen.pending.empty()) line += " nothing";
  if (seen.awaiting) line += " (awaiting)";
  decisions_.emplace_back(end_s_, line + " -> " + what);
}

bool ClosedLoopDiver::read_log(const Display& shown) {
  bool foreign = false;
  for (; log_read_ < shown.taken.size(); ++log_read_) {
    const std::string& g = shown.taken[log_read_];
    auto it = std::find_if(unseen_.begin(), unseen_.end(), [&g](const auto& u) { return u.second == g; });
    if (it == unseen_.end()) {
      foreign = true;
    } else {
      unseen_.erase(unseen_.begin(), it + 1);  // this one, and any older ones lost
    }
  }
  return foreign;
}

bool ClosedLoopDiver::held_not_taken() const {
  return !unseen_.empty() && unseen_.back().first + 1 == signed_.size();
}

void ClosedLoopDiver::act(const Display& shown) {
  if (finished_) return;
  reaction_s_ = reaction_base_ * draw(r_, d_.reaction_jitter);  // for the next look
  if (end_s_ >= give_up_s_ || statement_ >= statements_.size()) {
    note(shown, end_s_ >= give_up_s_ ? "gives up" : "done");
    return finish();
  }
  const std::vector<std::string>& meant = statements_[statement_];
  // What to sign now toward `meant`, the planned mistakes first.
  auto choose = [&](const Display& v) {
    if (!v.awaiting && abort_statement_ == static_cast<int>(statement_) &&
        v.pending == prefix(meant, static_cast<std::size_t>(abort_cut_))) {
      abort_statement_ = -1;
      return roles_.abort;
    }
    if (!v.awaiting && slip_statement_ == static_cast<int>(statement_) &&
        v.pending == prefix(meant, static_cast<std::size_t>(slip_at_))) {
      slip_statement_ = -1;
      return slip_sign_;
    }
    return next_sign(meant, v, roles_);
  };
  auto begin = [&](const std::string& g) {
    note(shown, "begins with " + g);
    unseen_.clear();  // a statement afresh: what is in the log now is past
    log_read_ = shown.taken.size();
    before_ = shown;
    in_statement_ = true;
    correcting_ = false;
    failed_corrections_ = 0;
    sign(g);
  };
  if (!in_statement_) return begin(choose(shown));

  const std::string& last = signed_.back();
  Display v = shown;
  const bool must_look = last == roles_.confirm || last == roles_.abort || shown.awaiting;
  bool waiting = false;  // reads_log: the sign held is not in the log yet, and nothing else came
  if (!must_look && r_.bernoulli(d_.look_away_probability)) {
    // Not looking: the diver takes it that the sign went in.
    note(shown, "looks away");
    correcting_ = false;  // nor sees whether an UNDO did its work
    v = before_;
    if (last == roles_.undo) {
      if (!v.pending.empty()) v.pending.pop_back();
    } else {
      v.pending.push_back(last);
    }
  } else {
    // Without the log, any change since the sign was begun is taken as its
    // effect, even a late view of the sign before it; with the log, only
    // the sign itself in the log, or a signal not made.
    if (reads_log_) waiting = !read_log(shown) && held_not_taken();
    const bool nothing_yet = reads_log_ ? waiting : v == before_;
    if ((nothing_yet || (last == roles_.abort && shown.dropped <= seen_dropped_)) && waited_s_ < patience_s_) {
      // Nothing yet (an ABORT: until the statement is seen dropped): hold it
      // on and look again.
      script_.steps.back().hold_s += d_.look_every_s;
      waited_s_ += d_.look_every_s;
      end_s_ = script_.duration_s();
      return;
    }
  }
  if (shown.completed > seen_completed_) {
    // A statement took effect: mine, next; another one (no read-back, or a
    // stray CONFIRM), mine again.
    seen_completed_ = shown.completed;
    seen_dropped_ = shown.dropped;
    if (shown.last_completed == meant) ++statement_;
    note(shown, shown.last_completed == meant ? "statement done" : "another statement ran: again");
    if (statement_ >= statements_.size()) return finish();
    return lower(d_.between_statements_s);
  }
  if (shown.dropped > seen_dropped_) {
    // Dropped (ABORT, a broken rule): the hand down, the statement again.
    seen_dropped_ = shown.dropped;
    note(shown, "statement dropped: again");
    return lower(d_.between_statements_s);
  }
  if (correcting_) {
    // The last UNDO was meant to take back the last signal, no more.
    correcting_ = false;
    if (v.pending != undone_ || v.awaiting) {
      ++failed_corrections_;
      note(shown, "the UNDO went wrong");
    }
  }
  std::string g = choose(v);
  if (g == roles_.undo && !roles_.abort.empty() && d_.restart_after > 0 &&
      failed_corrections_ >= d_.restart_after) {
    // Corrections keep going wrong: drop the statement, start it again.
    g = roles_.abort;
  } else if (g == roles_.undo) {
    correcting_ = true;
    undone_ = v.pending;
    if (!undone_.empty()) undone_.pop_back();
  }
  if (g.empty()) {
    script_.steps.back().hold_s += d_.look_every_s;
    end_s_ = script_.duration_s();
    return;
  }
  const bool not_taken = g == last && (reads_log_ ? waiting : v == before_);
  note(v, (not_taken ? "again, lowered, closer: " : "signs ") + g);
  if (not_taken) {
    // Made and not taken: the hand down a moment, so the next one is seen
    // afresh, and closer to the camera.
    closer_.emplace_back(end_s_, std::min(closer_.back().second * d_.approach, 4.0));
    script_.steps.push_back(script_step("-", d_.retry_lowered_s, 0.0));
  }
  before_ = v;
  sign(g);
}

}  // namespace afeis::trials
