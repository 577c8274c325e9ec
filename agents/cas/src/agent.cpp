// CasAgent: the step cycle and the execution side of the CAS (skill units,
// parked actions waiting for World Modeller data, subgoals).
#include "marca/agents/cas/agent.hpp"

namespace marca::agents::cas {

using acl::TermView;
using acl::TermWriter;

CasAgent::CasAgent(MessagePort& port, AgentId me) noexcept
    : iai_(port, me, skb_), bridge_(skb_, iai_, *this) {
  capabilities_.fill(kNoTerm);
  evaluations_.fill(kNoTerm);
}

// ---- set-up ----

bool CasAgent::add_skill_unit(SkillUnit& unit) noexcept {
  for (SkillUnit*& u : units_) {
    if (u == nullptr) {
      u = &unit;
      return true;
    }
  }
  return false;
}

bool CasAgent::add_kind(std::array<TermRef, kCapabilities>& list, std::string_view head,
                        bool eval) noexcept {
  const TermRef k = skb_.terms().intern_kind(head);
  if (k == kNoTerm) return false;
  for (TermRef& slot : list) {
    if (slot == k) return true;
    if (slot != kNoTerm) continue;
    if (!bridge_.add(B(id()).agent(id(), k, eval))) return false;
    skb_.terms().retain(k);  // the list holds it too
    slot = k;
    return true;
  }
  return false;
}

bool CasAgent::add_capability(std::string_view head) noexcept {
  return add_kind(capabilities_, head, false);
}

bool CasAgent::add_evaluation(std::string_view head) noexcept {
  return add_kind(evaluations_, head, true);
}

bool CasAgent::believe_capable(AgentId peer, std::string_view head, bool eval) noexcept {
  const TermRef k = skb_.terms().intern_kind(head);
  return k != kNoTerm && bridge_.add(B(id()).agent(peer, k, eval));
}

bool CasAgent::believe(TermView proposition) noexcept {
  if (!check_proposition(proposition).ok) return false;
  const TermRef p = skb_.terms().intern(proposition);
  return p != kNoTerm && bridge_.believe(p);  // a functional p replaces the older value
}

TermRef CasAgent::desire(TermView action) noexcept {
  if (!check_action(action).ok) return kNoTerm;
  const TermRef a = skb_.terms().intern(action);
  if (a == kNoTerm || !bridge_.add(D(id()).done(a))) return kNoTerm;
  return a;
}

bool CasAgent::drop_desire(TermRef a) noexcept { return bridge_.remove(D(id()).done(a)); }

TermRef CasAgent::want_to_know(TermView beta) noexcept {
  if (!check_proposition(beta).ok) return kNoTerm;
  const TermRef b = skb_.terms().intern(beta);
  if (b == kNoTerm || !bridge_.add(D(id()).done_eval(b))) return kNoTerm;
  return b;
}

TermRef CasAgent::adopt_subgoal(TermRef parent, TermView child) noexcept {
  if (!check_action(child).ok) return kNoTerm;
  const TermRef c = skb_.terms().intern(child);
  if (c == kNoTerm) return kNoTerm;
  Subgoal* slot = nullptr;
  for (Subgoal& s : subgoals_) {
    if (s.used && s.parent == parent && s.child == c) return c;
    if (!s.used && slot == nullptr) slot = &s;
  }
  if (slot == nullptr) {
    ++counters_.subgoal_full;
    return kNoTerm;
  }
  *slot = Subgoal{true, parent, c};
  skb_.terms().retain(parent);
  skb_.terms().retain(c);
  if (!bridge_.add(D(id()).done(c))) {
    unlink_subgoal(c);
    return kNoTerm;
  }
  return c;
}

// ---- inspection ----

const SkillUnit* CasAgent::active_unit() const noexcept {
  return active_.unit < kSkillUnits ? units_[active_.unit] : nullptr;
}

std::size_t CasAgent::parked_count() const noexcept {
  std::size_t n = 0;
  for (const Parked& p : parked_) n += p.used ? 1U : 0U;
  return n;
}

std::size_t CasAgent::subgoal_count() const noexcept {
  std::size_t n = 0;
  for (const Subgoal& s : subgoals_) n += s.used ? 1U : 0U;
  return n;
}

bool CasAgent::idle() const noexcept {
  return skb_.pending_events() == 0 && iai_.queued() == 0;
}

bool CasAgent::healthy() const noexcept {
  return skb_.counters().event_overflow == 0 && skb_.counters().full == 0 &&
         bridge_.counters().skb_errors == 0 && iai_.counters().event_overflow == 0 &&
         skb_.terms().full_count() == 0;
}

// ---- the step ----

void CasAgent::step(std::int64_t now_ms) noexcept {
  now_ms_ = now_ms;
  ++counters_.steps;
  iai_.step(now_ms);
  process_events(kEventsPerStep);
  acl::AclMessage msg;
  for (std::size_t k = 0; k < kInboxPerStep; ++k) {
    if (skb_.event_room() < kEventsPerMessage) {
      ++counters_.inbox_deferred;
      break;
    }
    if (!iai_.receive(msg)) break;
    bridge_.on_message(msg, now_ms);
    // Each message's consequences go out before the next message is read,
    // so replies keep the order of the requests.
    process_events(kEventsPerStep);
  }
  maybe_reselect();
  step_unit();
  process_events(kEventsPerStep);
  skb_.terms().collect();
}

void CasAgent::process_events(std::size_t budget) noexcept {
  Event e;
  for (std::size_t k = 0; k < budget && skb_.pop_event(e); ++k) {
    ++counters_.events;
    bridge_.on_event(e, now_ms_);
    skb_.event_done(e);
  }
}

void CasAgent::step_unit() noexcept {
  if (active_.action == kNoTerm || active_.unit >= kSkillUnits) return;
  SkillUnit* u = units_[active_.unit];
  const SkillStatus s = u->step(now_ms_);
  if (s == SkillStatus::kRunning) return;
  const TermRef a = active_.action;
  const bool done = s == SkillStatus::kDone;
  selector_->reward(active_.state, active_.unit, skill_reward(done), selector_state());
  skb_.terms().retain(a);
  active_ = Active{};
  skb_.terms().release(a);  // still held by the intention fact
  if (done) {
    ++counters_.skill_done;
    complete_intention(a);
  } else {
    ++counters_.skill_failed;
    fail_intention(a, "skill unit failed");
  }
}

// ---- execution ----

void CasAgent::execute(TermRef a) noexcept {
  const TermView v = skb_.terms().view(a);
  if (active_.action == a) return;
  if (active_.action != kNoTerm) {
    fail_intention(a, "busy with another action");
    return;
  }
  const ActionKind kind = action_kind(v);
  const std::array<bool, kSkillUnits> eligible = eligible_for(kind);
  bool any = false;
  for (bool e : eligible) any = any || e;
  if (!any) {
    fail_intention(a, "no skill unit handles the action");
    return;
  }
  const SelectorState state = selector_state();
  const UnitChoice c = selector_->select(state, kind, units_, eligible);
  selector_log_.record(SelectorLogEntry{now_ms_, kind, state, c.unit, c.reason});
  if (c.unit >= kSkillUnits || !eligible[c.unit]) {
    fail_intention(a, "the selector chose no unit");
    return;
  }
  active_.state = state;
  (void)translate_and_start(a, c.unit);
}

std::array<bool, kSkillUnits> CasAgent::eligible_for(ActionKind kind) const noexcept {
  std::array<bool, kSkillUnits> eligible{};
  for (std::size_t k = 0; k < kSkillUnits; ++k) {
    eligible[k] = units_[k] != nullptr && units_[k]->handles(kind);
  }
  return eligible;
}

void CasAgent::maybe_reselect() noexcept {
  if (reselect_period_ms_ <= 0 || active_.action == kNoTerm || now_ms_ < next_reselect_ms_) return;
  next_reselect_ms_ = now_ms_ + reselect_period_ms_;
  const TermRef a = active_.action;
  const ActionKind kind = action_kind(skb_.terms().view(a));
  const SelectorState s = selector_state();
  selector_->reward(active_.state, active_.unit, step_reward(), s);
  active_.state = s;
  const std::array<bool, kSkillUnits> eligible = eligible_for(kind);
  const UnitChoice c = selector_->select(s, kind, units_, eligible);
  if (c.unit >= kSkillUnits || !eligible[c.unit] || c.unit == active_.unit) return;
  selector_log_.record(SelectorLogEntry{now_ms_, kind, s, c.unit, c.reason});
  SkillParams params;
  TermSlot query;
  if (bridge_.translate(a, units_[c.unit]->kind(), params, query) != Translation::kReady) {
    // Switching would need World Modeller data: keep the running unit.
    ++counters_.switch_deferred;
    return;
  }
  units_[active_.unit]->cancel();
  if (!units_[c.unit]->start(params, now_ms_)) {
    ++counters_.skill_failed;
    fail_intention(a, "skill unit refused to start");
    return;
  }
  ++counters_.skill_started;
  ++counters_.unit_switches;
  active_.unit = c.unit;
}

bool CasAgent::switch_unit(const SkillUnit& unit) noexcept {
  if (active_.action == kNoTerm) return false;
  std::uint8_t k = 0;
  while (k < kSkillUnits && units_[k] != &unit) ++k;
  if (k >= kSkillUnits || k == active_.unit) return false;
  const TermRef a = active_.action;
  if (!units_[k]->handles(action_kind(skb_.terms().view(a)))) return false;
  SkillParams params;
  TermSlot query;
  if (bridge_.translate(a, units_[k]->kind(), params, query) != Translation::kReady) return false;
  selector_->reward(active_.state, active_.unit, step_reward(), selector_state());
  units_[active_.unit]->cancel();
  if (!units_[k]->start(params, now_ms_)) {
    ++counters_.skill_failed;
    fail_intention(a, "skill unit refused to start");
    return true;  // the action ended (failed): nothing runs on
  }
  ++counters_.skill_started;
  ++counters_.unit_switches;
  active_.unit = k;
  active_.state = selector_state();
  return true;
}

bool CasAgent::translate_and_start(TermRef a, std::uint8_t unit) noexcept {
  SkillParams params;
  TermSlot query;
  switch (bridge_.translate(a, units_[unit]->kind(), params, query)) {
    case Translation::kReady: start_unit(a, unit, params); return true;
    case Translation::kInvalid: fail_intention(a, "cannot translate the action for the unit"); return false;
    case Translation::kNeedInfo: break;
  }
  // Park the action and ask; the +B_me φ of the answer resumes it.
  for (Parked& p : parked_) {
    if (p.used && p.action == a) return false;  // already waiting
  }
  Parked* slot = nullptr;
  for (Parked& p : parked_) {
    if (!p.used) {
      slot = &p;
      break;
    }
  }
  if (slot == nullptr) {
    ++counters_.park_full;
    fail_intention(a, "no room to park the action");
    return false;
  }
  const TermRef q = skb_.terms().intern(query.root());
  if (q == kNoTerm) {
    fail_intention(a, "SKB term table full");
    return false;
  }
  *slot = Parked{true, a, q, unit};
  skb_.terms().retain(a);
  skb_.terms().retain(q);
  ++counters_.parked;
  if (!bridge_.add(D(id()).done_eval(q))) {
    unpark(static_cast<std::size_t>(slot - parked_.data()));
    fail_intention(a, "SKB full");
  }
  return false;
}

void CasAgent::start_unit(TermRef a, std::uint8_t unit, const SkillParams& params) noexcept {
  if (!units_[unit]->start(params, now_ms_)) {
    ++counters_.skill_failed;
    fail_intention(a, "skill unit refused to start");
    return;
  }
  ++counters_.skill_started;
  active_.action = a;
  active_.unit = unit;
  next_reselect_ms_ = now_ms_ + reselect_period_ms_;
  skb_.terms().retain(a);
}

void CasAgent::unpark(std::size_t k) noexcept {
  Parked& p = parked_[k];
  if (!p.used) return;
  skb_.terms().release(p.action);
  skb_.terms().release(p.query);
  p = Parked{};
}

void CasAgent::complete_intention(TermRef a) noexcept {
  const AgentId self = id();
  skb_.terms().retain(a);
  (void)bridge_.add(B(self).done(a));
  // Tell every requester: +D_i B_j Done(a) triggers inform.
  acl::AgentSet<kConversations> requesters;
  Pattern p = Pattern::of(B(self).D(self).done(a));
  p.any_agent_but(1, self);
  for (std::size_t k = 0; k < skb_.size(); ++k) {
    if (p.matches(skb_.at(k))) (void)requesters.add(skb_.at(k).prefix[1].agent);
  }
  for (AgentId j : requesters) (void)bridge_.add(D(self).B(j).done(a));
  (void)bridge_.remove(I(self).done(a));
  if (skb_.holds(D(self).done(a))) desire_achieved(a, self);
  skb_.terms().release(a);
}

void CasAgent::fail_active(std::string_view why) noexcept {
  if (active_.action == kNoTerm) return;
  if (active_.unit < kSkillUnits) {
    selector_->reward(active_.state, active_.unit, skill_reward(false), selector_state());
  }
  fail_intention(active_.action, why);
}

void CasAgent::fail_intention(TermRef a, std::string_view why) noexcept {
  bridge_.set_failure_reason(a, why);
  if (skb_.holds(I(id()).done(a))) {
    (void)bridge_.remove(I(id()).done(a));  // triggers failure to the requesters
  }
  if (skb_.holds(D(id()).done(a))) desire_failed(a, id(), why);
}

// ---- BridgeClient defaults ----

bool CasAgent::has_kind(const std::array<TermRef, kCapabilities>& list, TermView t) const noexcept {
  const std::string_view h = head_of(t);
  for (TermRef k : list) {
    if (k != kNoTerm && head_of(skb_.terms().view(k)) == h) return true;
  }
  return false;
}

bool CasAgent::can_do(TermView action) const noexcept { return has_kind(capabilities_, action); }

bool CasAgent::can_evaluate(TermView beta) const noexcept { return has_kind(evaluations_, beta); }

RequestDecision CasAgent::decide(AgentId, TermView action) noexcept {
  if (!can_do(action)) return {Decision::kReject, "not capable of the action"};
  if (!feasible(action)) return {Decision::kReject, "not feasible now"};
  if (active_.action != kNoTerm && !(skb_.terms().view(active_.action).valid() &&
                                     skb_.terms().find(action) == active_.action)) {
    ++counters_.busy_rejections;
    return {Decision::kReject, "busy with another action"};
  }
  return {Decision::kAccept, "capable and feasible"};
}

EvalOutcome CasAgent::evaluate(TermView beta, TermWriter& answer) noexcept {
  // query-ref (pose "p1") and query-if (door-state "door-3" open) alike: find
  // the believed proposition with the same head and first argument.
  const std::string_view head = head_of(beta);
  const TermView name = beta.child(1);
  for (std::size_t k = 0; k < skb_.size(); ++k) {
    const Fact& f = skb_.at(k);
    if (f.depth != 1 || f.prefix[0].op != Modality::kBelief || f.prefix[0].agent != id() ||
        f.prefix[0].negated || f.pred != Predicate::kHolds || f.pred_negated || f.eval) {
      continue;
    }
    const TermView t = skb_.terms().view(f.term);
    if (head_of(t) != head || t.size() < 2 || t.child(1).kind() != name.kind() ||
        t.child(1).text() != name.text()) {
      continue;
    }
    if (beta.size() > 2 && skb_.terms().find(beta) != f.term) return EvalOutcome::kFalse;
    return copy_term(t, answer) == acl::TermStatus::kOk ? EvalOutcome::kAnswer
                                                        : EvalOutcome::kUnknown;
  }
  return EvalOutcome::kUnknown;
}

void CasAgent::intention_adopted(TermRef a) noexcept { execute(a); }

void CasAgent::intention_dropped(TermRef a) noexcept {
  if (active_.action == a) {
    if (active_.unit < kSkillUnits) units_[active_.unit]->cancel();
    active_ = Active{};
    skb_.terms().release(a);
  }
  for (std::size_t k = 0; k < kParkedActions; ++k) {
    if (parked_[k].used && parked_[k].action == a) {
      (void)bridge_.remove(D(id()).done_eval(parked_[k].query));
      unpark(k);
    }
  }
  // Subgoals served this intention: drop them (their cancel follows).
  for (Subgoal& s : subgoals_) {
    if (s.used && s.parent == a) (void)bridge_.remove(D(id()).done(s.child));
  }
}

TermRef CasAgent::parent_of(TermRef child) const noexcept {
  for (const Subgoal& s : subgoals_) {
    if (s.used && s.child == child) return s.parent;
  }
  return kNoTerm;
}

void CasAgent::unlink_subgoal(TermRef child) noexcept {
  for (Subgoal& s : subgoals_) {
    if (!s.used || s.child != child) continue;
    skb_.terms().release(s.parent);
    skb_.terms().release(s.child);
    s = Subgoal{};
  }
}

void CasAgent::desire_achieved(TermRef a, AgentId by) noexcept {
  const AgentId self = id();
  skb_.terms().retain(a);
  if (by != self) {
    (void)bridge_.remove(B(self).B(by).D(self).done(a));
    (void)bridge_.remove(B(self).I(by).done(a));
    (void)bridge_.remove(B(self).feasible(a));
  }
  const TermRef parent = parent_of(a);
  if (parent != kNoTerm) skb_.terms().retain(parent);
  unlink_subgoal(a);
  (void)bridge_.remove(D(self).done(a));  // achieved; its retraction forgets a
  if (parent != kNoTerm) {
    on_subgoal_done(parent, a);
    skb_.terms().release(parent);
  } else {
    on_desire_achieved(a, by);
  }
  skb_.terms().release(a);
}

void CasAgent::on_subgoal_done(TermRef parent, TermRef) noexcept {
  for (const Subgoal& s : subgoals_) {
    if (s.used && s.parent == parent) return;  // more to wait for
  }
  if (skb_.holds(I(id()).done(parent))) complete_intention(parent);
}

void CasAgent::desire_failed(TermRef a, AgentId by, std::string_view why) noexcept {
  const TermRef parent = parent_of(a);
  if (parent == kNoTerm) {
    on_desire_failed(a, by, why);
    return;
  }
  // A subgoal that cannot be achieved makes its intention fail upwards.
  skb_.terms().retain(parent);
  unlink_subgoal(a);
  (void)bridge_.remove(D(id()).done(a));
  fail_intention(parent, why);
  skb_.terms().release(parent);
}

void CasAgent::desire_dropped(TermRef a) noexcept { unlink_subgoal(a); }

void CasAgent::belief_added(TermRef) noexcept {
  for (std::size_t k = 0; k < kParkedActions; ++k) {
    Parked& p = parked_[k];
    if (!p.used) continue;
    SkillParams params;
    TermSlot query;
    const Translation t = bridge_.translate(p.action, units_[p.unit]->kind(), params, query);
    if (t == Translation::kNeedInfo && skb_.terms().find(query.root()) == p.query) continue;
    const TermRef a = p.action;
    const std::uint8_t unit = p.unit;
    skb_.terms().retain(a);
    unpark(k);
    (void)translate_and_start(a, unit);  // ready, or parks again for the next item
    skb_.terms().release(a);
  }
}

void CasAgent::query_failed(TermRef beta) noexcept {
  for (std::size_t k = 0; k < kParkedActions; ++k) {
    Parked& p = parked_[k];
    if (!p.used || p.query != beta) continue;
    const TermRef a = p.action;
    skb_.terms().retain(a);
    unpark(k);
    fail_intention(a, "the World Modeller could not tell");
    skb_.terms().release(a);
  }
}

}  // namespace marca::agents::cas
