// Semantic Bridge: Table 1 of the MARCA paper as code. Each act is a function
// that checks the row's preconditions and applies the sender's effects; each
// receive_* applies the receiver's; on_event holds the triggers. Notation in
// comments follows Table 1 (i sends to j).
#include "marca/agents/cas/bridge.hpp"

namespace marca::agents::cas {

using acl::AclMessage;
using acl::Performative;
using acl::TermView;
using acl::TermWriter;

namespace {

using Code = ActResult::Code;

std::size_t idx(Performative p) noexcept { return static_cast<std::size_t>(p); }

bool same_name(TermView a, TermView b) noexcept {
  return a.valid() && b.valid() && a.kind() == b.kind() && a.text() == b.text();
}

// φ under a prefix: B(me) + φ, D(me).B(j) + φ.
Fact with_formula(FactBuilder b, const Formula& phi) noexcept {
  if (phi.negated) b.Not();
  switch (phi.pred) {
    case Predicate::kDone: return b.done(phi.term);
    case Predicate::kFeasible: return b.feasible(phi.term);
    case Predicate::kHolds:
    case Predicate::kAgent: break;
  }
  return b.holds(phi.term);
}

// Collects the agents k of facts matching `p` (k at prefix layer `layer`)
// before acting, because acting changes the SKB being scanned.
template <std::size_t N>
void collect_agents(const Skb& skb, const Pattern& p, std::size_t layer, acl::AgentSet<N>& out) noexcept {
  for (std::size_t k = 0; k < skb.size(); ++k) {
    if (p.matches(skb.at(k))) (void)out.add(skb.at(k).prefix[layer].agent);
  }
}

}  // namespace

// ---- bookkeeping ----

void SemanticBridge::note(Performative p, AgentId peer, bool incoming, std::string_view why,
                          std::int64_t now_ms) noexcept {
  BridgeLogEntry e{now_ms, p, peer, incoming, ReasonText(why)};
  if (log_count_ == kBridgeLog) {
    log_[log_head_] = e;
    log_head_ = (log_head_ + 1) % kBridgeLog;
    ++counters_.log_overwritten;
    return;
  }
  log_[(log_head_ + log_count_) % kBridgeLog] = e;
  ++log_count_;
}

ActResult SemanticBridge::refused(Performative p, AgentId j, std::string_view why,
                                  std::int64_t now_ms) noexcept {
  ++counters_.precondition_refused;
  note(p, j, false, why, now_ms);
  return ActResult{Code::kPrecondition, why};
}

bool SemanticBridge::add(const Fact& f) noexcept {
  const SkbResult r = skb_.assert_fact(f);
  if (r == SkbResult::kAdded || r == SkbResult::kPresent) return true;
  ++counters_.skb_errors;
  note(Performative::kInform, kNoAgent, false, to_string(r), now_ms_);
  return false;
}

bool SemanticBridge::believe(TermRef p) noexcept {
  const Fact belief = B(me()).holds(p);
  const TermView t = skb_.terms().view(p);
  if (!t.valid() || skb_.holds(belief) || !is_functional(proposition_kind(t)) ||
      is_query_pattern(t)) {
    return add(belief);
  }
  // Older values of the same key, told or negated: (pose p1 ...) replaces
  // every B_me (pose p1 ...) and B_me not (pose p1 ...) except p itself (whose
  // negation the SKB's belief revision handles).
  auto stale = [&](const Fact& f) {
    return f.depth == 1 && f.prefix[0].op == Modality::kBelief && f.prefix[0].agent == me() &&
           !f.prefix[0].negated && f.pred == Predicate::kHolds && !f.eval && f.term != p &&
           same_key(skb_.terms().view(f.term), t);
  };
  std::size_t n = 0;
  for (std::size_t k = 0; k < skb_.size(); ++k) n += stale(skb_.at(k)) ? 1U : 0U;
  // All or nothing: the retractions and the assert (and its revision) each
  // need an event.
  if (skb_.event_room() < n + 2U) {
    ++counters_.skb_errors;
    note(Performative::kInform, kNoAgent, false, "SKB event queue full", now_ms_);
    return false;
  }
  std::size_t k = 0;
  // Removal swaps the last fact in: at most size() removals plus size() advances.
  for (std::size_t guard = 0; guard < 2U * Skb::kCapacity && k < skb_.size(); ++guard) {
    const Fact f = skb_.at(k);
    if (!stale(f)) {
      ++k;
      continue;
    }
    if (!remove(f)) return false;
    ++counters_.functional_replaced;
  }
  return add(belief);
}

bool SemanticBridge::remove(const Fact& f) noexcept {
  const SkbResult r = skb_.retract(f);
  if (r == SkbResult::kRemoved || r == SkbResult::kAbsent) return true;
  ++counters_.skb_errors;
  note(Performative::kInform, kNoAgent, false, to_string(r), now_ms_);
  return false;
}

ActResult SemanticBridge::transmit(AclMessage& msg, TermRef subject, std::int64_t now_ms) noexcept {
  const SendStatus s = iai_.send(msg, now_ms, subject);
  if (accepted(s)) {
    ++counters_.sent[idx(msg.performative)];
    return ActResult{s == SendStatus::kSent ? Code::kSent : Code::kQueued, to_string(s)};
  }
  ++counters_.send_failures;
  note(msg.performative, msg.receivers[0], false, to_string(s), now_ms);
  return ActResult{Code::kSendFailed, to_string(s)};
}

bool SemanticBridge::write_subject(AclMessage& msg, TermRef a, std::string_view why) const noexcept {
  TermWriter w(msg.content);
  const TermView v = skb_.terms().view(a);
  if (!why.empty()) {
    (void)w.open();
    (void)copy_term(v, w);
    (void)w.string(why);
    (void)w.close();
  } else {
    (void)copy_term(v, w);
  }
  return w.finish() == acl::TermStatus::kOk;
}

TermRef SemanticBridge::read_subject(const AclMessage& msg, bool& eval, std::string_view& why) noexcept {
  eval = false;
  TermView c = msg.content.root();
  TermView subject = c;
  if (c.is_list() && c.first_child().is_list()) {
    // (a "reason")
    subject = c.first_child();
    const TermView r = subject.next();
    if (r.valid() && r.kind() == acl::TermKind::kString) why = r.text();
  }
  if (head_of(subject) == "eval") {
    if (subject.size() != 2 || !check_proposition(subject.child(1)).ok) {
      why = "eval takes one ontology proposition";
      return kNoTerm;
    }
    eval = true;
    subject = subject.child(1);
  } else {
    const OntologyCheck chk = check_action(subject);
    if (!chk.ok) {
      why = chk.reason;
      return kNoTerm;
    }
  }
  TermStatusCode st{};
  const TermRef t = skb_.terms().intern(subject, &st);
  if (t == kNoTerm) {
    ++counters_.capacity;
    why = st == TermStatusCode::kTableFull ? "SKB term table full" : "action term too large";
  }
  return t;
}

void SemanticBridge::not_understood(const AclMessage& msg, std::string_view why,
                                    std::int64_t now_ms) noexcept {
  note(msg.performative, msg.sender, true, why, now_ms);
  // Never answer a not-understood: two agents must not echo forever.
  if (msg.performative == Performative::kNotUnderstood) return;
  AclMessage out;
  out.performative = Performative::kNotUnderstood;
  if (!out.receivers.add(msg.sender)) return;
  Iai::thread_reply_to(msg, out);
  TermWriter w(out.content);
  (void)w.open();
  (void)w.symbol(acl::to_string(msg.performative));
  (void)w.string(why);
  (void)w.close();
  if (w.finish() != acl::TermStatus::kOk) return;
  ++counters_.not_understood_sent;
  (void)transmit(out, kNoTerm, now_ms);
}

// ---- capability and belief lookups ----

bool SemanticBridge::believes_capable(AgentId j, TermRef a, bool eval) const noexcept {
  acl::TermBuffer<2, 64> kind;
  TermWriter w(kind);
  (void)w.open();
  (void)w.symbol(head_of(skb_.terms().view(a)));
  (void)w.close();
  if (w.finish() != acl::TermStatus::kOk) return false;
  const TermRef k = skb_.terms().find(kind.root());
  if (k == kNoTerm) return false;
  return skb_.holds(B(me()).agent(j, k, eval));
}

AgentId SemanticBridge::capable_peer(TermRef a, bool eval) const noexcept {
  for (std::size_t k = 0; k < skb_.size(); ++k) {
    const Fact& f = skb_.at(k);
    if (f.pred != Predicate::kAgent || f.depth != 1 || f.prefix[0].agent != me() ||
        f.prefix[0].op != Modality::kBelief || f.eval != eval || f.pred_agent == me()) {
      continue;
    }
    if (head_of(skb_.terms().view(f.term)) == head_of(skb_.terms().view(a))) return f.pred_agent;
  }
  return kNoAgent;
}

TermView SemanticBridge::believed(std::string_view head, TermView place) const noexcept {
  for (std::size_t k = 0; k < skb_.size(); ++k) {
    const Fact& f = skb_.at(k);
    if (f.depth != 1 || f.prefix[0].op != Modality::kBelief || f.prefix[0].agent != me() ||
        f.prefix[0].negated || f.pred != Predicate::kHolds || f.pred_negated || f.eval) {
      continue;
    }
    const TermView t = skb_.terms().view(f.term);
    if (head_of(t) == head && t.size() >= 3 && same_name(t.child(1), place)) return t;
  }
  return {};
}

// ---- the acts ----

ActResult SemanticBridge::inform(AgentId j, const Formula& phi, std::int64_t now_ms,
                                 int conversation) noexcept {
  // Precondition: B_i φ.
  if (!skb_.holds(with_formula(B(me()), phi))) {
    return refused(Performative::kInform, j, "B_i phi does not hold", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kInform;
  if (!msg.receivers.add(j)) return ActResult{Code::kSendFailed, "bad receiver"};
  TermWriter w(msg.content);
  if (write_formula(w, phi, skb_.terms()) != acl::TermStatus::kOk) {
    ++counters_.capacity;
    return ActResult{Code::kCapacity, "formula does not fit a message"};
  }
  int conv = conversation;
  if (conv < 0 && phi.pred == Predicate::kDone && !phi.negated) {
    conv = iai_.find(ConvRole::kResponder, j, phi.term);
  }
  iai_.thread_reply(conv, msg);
  const ActResult r = transmit(msg, phi.term, now_ms);
  if (!r.sent()) return r;
  if (conv >= 0) iai_.close(conv);
  (void)remove(with_formula(D(me()).B(j), phi));  // sender: -D_i B_j φ
  return r;
}

ActResult SemanticBridge::request(AgentId j, TermRef a, std::int64_t now_ms) noexcept {
  const TermView v = skb_.terms().view(a);
  if (!v.valid()) return refused(Performative::kRequest, j, "no such action term", now_ms);
  if (client_.can_do(v) || believes_capable(me(), a, false)) {
    return refused(Performative::kRequest, j, "not B_i Agent(i,a) fails: the sender can do it", now_ms);
  }
  if (!believes_capable(j, a, false)) {
    return refused(Performative::kRequest, j, "B_i Agent(j,a) does not hold", now_ms);
  }
  if (!client_.preconditions(v)) {
    return refused(Performative::kRequest, j, "Preconditions(a) do not hold", now_ms);
  }
  if (skb_.holds(B(me()).B(j).D(me()).done(a))) {
    return refused(Performative::kRequest, j, "B_i B_j D_i Done(a) already holds", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kRequest;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, a, {})) return ActResult{Code::kCapacity, "action does not fit"};
  const int conv = iai_.open_initiator(msg, a, now_ms, cfg_.request_reply_by_ms);
  if (conv < 0) {
    ++counters_.capacity;
    note(Performative::kRequest, j, false, "conversation table full", now_ms);
    return ActResult{Code::kCapacity, "conversation table full"};
  }
  const ActResult r = transmit(msg, a, now_ms);
  if (!r.sent()) {
    iai_.close(conv);
    return r;
  }
  (void)add(B(me()).B(j).D(me()).done(a));  // sender: +B_i B_j D_i Done(a)
  // j's answer to an earlier request (refuse or failure: B_i ¬I_j Done(a)) is
  // superseded; kept, it would block cancelling this one.
  (void)remove(B(me()).Not().I(j).done(a));
  return r;
}

ActResult SemanticBridge::agree(AgentId j, TermRef a, std::int64_t now_ms) noexcept {
  if (!skb_.holds(B(me()).D(j).done(a))) {
    return refused(Performative::kAgree, j, "B_i D_j Done(a) does not hold", now_ms);
  }
  if (skb_.holds(B(me()).B(j).I(me()).done(a))) {
    return refused(Performative::kAgree, j, "B_i B_j I_i Done(a) already holds", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kAgree;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, a, {})) return ActResult{Code::kCapacity, "action does not fit"};
  const int conv = iai_.find(ConvRole::kResponder, j, a);
  iai_.thread_reply(conv, msg);
  const ActResult r = transmit(msg, a, now_ms);
  if (!r.sent()) return r;
  iai_.set_agreed(conv);
  (void)add(B(me()).B(j).I(me()).done(a));  // sender: +B_i B_j I_i Done(a)
  return r;
}

ActResult SemanticBridge::refuse(AgentId j, TermRef a, std::string_view why, std::int64_t now_ms) noexcept {
  if (!skb_.holds(B(me()).D(j).done(a))) {
    return refused(Performative::kRefuse, j, "B_i D_j Done(a) does not hold", now_ms);
  }
  if (skb_.holds(B(me()).B(j).Not().I(me()).done(a))) {
    return refused(Performative::kRefuse, j, "B_i B_j not I_i Done(a) already holds", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kRefuse;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, a, why.empty() ? std::string_view{"refused"} : why)) {
    return ActResult{Code::kCapacity, "action does not fit"};
  }
  const int conv = iai_.find(ConvRole::kResponder, j, a);
  iai_.thread_reply(conv, msg);
  const ActResult r = transmit(msg, a, now_ms);
  if (!r.sent()) return r;
  iai_.close(conv);
  (void)add(B(me()).B(j).Not().I(me()).done(a));  // sender: +B_i B_j ¬I_i Done(a)
  return r;
}

ActResult SemanticBridge::cancel(AgentId j, TermRef a, std::int64_t now_ms) noexcept {
  // Table 1 writes B_i B_j I_i Done(a) here, copied from the failure row; the
  // canceller is the requester, so we check its record of the request
  // (B_i B_j D_i Done(a)): cancel must work before the agree arrives too.
  if (!skb_.holds(B(me()).B(j).D(me()).done(a))) {
    return refused(Performative::kCancel, j, "B_i B_j D_i Done(a) does not hold", now_ms);
  }
  if (skb_.holds(B(me()).done(a))) {
    return refused(Performative::kCancel, j, "Done(a) already holds", now_ms);
  }
  if (skb_.holds(B(me()).Not().I(j).done(a))) {
    return refused(Performative::kCancel, j, "B_i not I_j Done(a): j already gave up", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kCancel;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, a, {})) return ActResult{Code::kCapacity, "action does not fit"};
  const int conv = iai_.find(ConvRole::kInitiator, j, a);
  iai_.thread_reply(conv, msg);
  const ActResult r = transmit(msg, a, now_ms);
  if (!r.sent()) return r;
  iai_.close(conv);
  // Sender: the request and what j said about it are void.
  (void)remove(B(me()).B(j).D(me()).done(a));
  (void)remove(B(me()).I(j).done(a));
  (void)remove(B(me()).feasible(a));
  return r;
}

ActResult SemanticBridge::failure(AgentId j, TermRef a, std::string_view why, std::int64_t now_ms) noexcept {
  if (!skb_.holds(B(me()).B(j).I(me()).done(a))) {
    return refused(Performative::kFailure, j, "B_i B_j I_i Done(a) does not hold", now_ms);
  }
  if (skb_.holds(B(me()).done(a))) {
    return refused(Performative::kFailure, j, "Done(a) already holds", now_ms);
  }
  AclMessage msg;
  msg.performative = Performative::kFailure;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, a, why.empty() ? std::string_view{"failed"} : why)) {
    return ActResult{Code::kCapacity, "action does not fit"};
  }
  const int conv = iai_.find(ConvRole::kResponder, j, a);
  iai_.thread_reply(conv, msg);
  const ActResult r = transmit(msg, a, now_ms);
  if (!r.sent()) return r;
  iai_.close(conv);
  (void)remove(B(me()).B(j).I(me()).done(a));  // sender: ¬B_i B_j I_i Done(a)
  return r;
}

ActResult SemanticBridge::query(AgentId j, TermRef beta, Performative kind, std::int64_t now_ms) noexcept {
  const TermView v = skb_.terms().view(beta);
  if (!v.valid()) return refused(kind, j, "no such query term", now_ms);
  if (client_.can_evaluate(v) || believes_capable(me(), beta, true)) {
    return refused(kind, j, "not B_i Agent(i,Eval(beta)) fails: the sender can evaluate it", now_ms);
  }
  if (!believes_capable(j, beta, true)) {
    return refused(kind, j, "B_i Agent(j,Eval(beta)) does not hold", now_ms);
  }
  AclMessage msg;
  msg.performative = kind;
  (void)msg.receivers.add(j);
  if (!write_subject(msg, beta, {})) return ActResult{Code::kCapacity, "query does not fit"};
  const int conv = iai_.open_initiator(msg, beta, now_ms, cfg_.query_reply_by_ms);
  if (conv < 0) {
    ++counters_.capacity;
    note(kind, j, false, "conversation table full", now_ms);
    return ActResult{Code::kCapacity, "conversation table full"};
  }
  const ActResult r = transmit(msg, beta, now_ms);
  if (!r.sent()) iai_.close(conv);
  return r;  // sender: no effect (Table 1)
}

// ---- receipt ----

void SemanticBridge::on_message(const AclMessage& msg, std::int64_t now_ms) noexcept {
  now_ms_ = now_ms;
  ++counters_.received[idx(msg.performative) < acl::kPerformativeCount ? idx(msg.performative) : 0];
  if (!msg.ontology.empty() && msg.ontology.view() != kOntology) {
    not_understood(msg, "ontology is not marca", now_ms);
    return;
  }
  if (msg.content.empty() && msg.performative != Performative::kNotUnderstood) {
    not_understood(msg, "empty content", now_ms);
    return;
  }
  switch (msg.performative) {
    case Performative::kInform:
    case Performative::kInformRef:
    case Performative::kInformIf: receive_inform(msg, now_ms); return;
    case Performative::kRequest: receive_request(msg, now_ms); return;
    case Performative::kAgree: receive_agree(msg, now_ms); return;
    case Performative::kRefuse: receive_refuse(msg, now_ms); return;
    case Performative::kCancel: receive_cancel(msg, now_ms); return;
    case Performative::kFailure: receive_failure(msg, now_ms, false); return;
    case Performative::kNotUnderstood: receive_failure(msg, now_ms, true); return;
    case Performative::kQueryRef:
    case Performative::kQueryIf: receive_query(msg, now_ms); return;
    default: not_understood(msg, "performative outside the MARCA vocabulary", now_ms); return;
  }
}

void SemanticBridge::receive_inform(const AclMessage& msg, std::int64_t now_ms) noexcept {
  std::string_view why;
  const auto phi = read_formula(msg.content.root(), skb_.terms(), why);
  if (!phi) {
    not_understood(msg, why, now_ms);
    return;
  }
  if (phi->pred == Predicate::kHolds && pre_bridge(proposition_kind(skb_.terms().view(phi->term)))) {
    ++counters_.pre_bridge_terms;
    not_understood(msg, "alerts are for the Plan Sequencer's filter", now_ms);
    return;
  }
  // receiver: +B_j φ; a functional proposition replaces the older value.
  if (phi->pred == Predicate::kHolds && !phi->negated) {
    (void)believe(phi->term);
  } else {
    (void)add(with_formula(B(me()), *phi));
  }
  const int conv = iai_.find_reply(msg);
  if (conv >= 0) {
    const Conversation c = iai_.at(conv);
    if (c.opened_by == Performative::kQueryRef || c.opened_by == Performative::kQueryIf) {
      iai_.close(conv);
      (void)remove(D(me()).done_eval(c.subject));  // the query is answered
    }
  }
  if (phi->pred == Predicate::kDone && !phi->negated) {
    const int req = iai_.find(ConvRole::kInitiator, msg.sender, phi->term);
    if (req >= 0) iai_.close(req);
    if (skb_.holds(D(me()).done(phi->term))) client_.desire_achieved(phi->term, msg.sender);
  }
  // A new proposition reaches parked actions through its +B_j φ event.
}

void SemanticBridge::receive_request(const AclMessage& msg, std::int64_t now_ms) noexcept {
  const TermView content = msg.content.root();
  const OntologyCheck chk = check_action(content);
  if (!chk.ok) {
    not_understood(msg, chk.reason, now_ms);
    return;
  }
  if (pre_bridge(action_kind(content))) {
    // The Sentry's / Plan Sequencer's filter takes these before its bridge;
    // reaching a bridge means the wrong agent was asked.
    ++counters_.pre_bridge_terms;
    not_understood(msg, action_kind(content) == ActionKind::kInhibit
                            ? std::string_view{"inhibit is for the Sentry's filter"}
                            : std::string_view{"resume is for the Plan Sequencer's filter"},
                   now_ms);
    return;
  }
  TermStatusCode st{};
  const TermRef a = skb_.terms().intern(content, &st);
  const AgentId i = msg.sender;
  auto refuse_raw = [&](std::string_view why) {
    // Capacity refusal outside Table 1: the agent cannot even hold the
    // request, so it answers from the message alone and changes nothing.
    ++counters_.capacity;
    note(Performative::kRequest, i, true, why, now_ms);
    AclMessage out;
    out.performative = Performative::kRefuse;
    (void)out.receivers.add(i);
    Iai::thread_reply_to(msg, out);
    TermWriter w(out.content);
    (void)w.open();
    (void)copy_term(content, w);
    (void)w.string(why);
    (void)w.close();
    if (w.finish() == acl::TermStatus::kOk) (void)transmit(out, kNoTerm, now_ms);
  };
  if (a == kNoTerm) {
    refuse_raw(st == TermStatusCode::kTableFull ? "SKB term table full" : "action term too large");
    return;
  }
  const int conv = iai_.find(ConvRole::kResponder, i, a) >= 0 ? iai_.find(ConvRole::kResponder, i, a)
                                                               : iai_.open_responder(msg, a);
  if (conv < 0) {
    refuse_raw("conversation table full");
    return;
  }
  if (skb_.size() + 3 > Skb::kCapacity || skb_.event_room() < 5) {
    iai_.close(conv);
    refuse_raw(skb_.event_room() < 5 ? "SKB event queue full" : "SKB full");
    return;
  }
  // A new request opens a new exchange: what j told i about an earlier one
  // (B_j B_i ¬I_j Done(a), the refuse's sender effect) no longer holds, and
  // would block the refuse precondition ¬B_j B_i ¬I_j Done(a).
  (void)remove(B(me()).B(i).Not().I(me()).done(a));
  // A refuse that never went out (send failed) left its trigger desire; it
  // must not swallow the event of this request's rejection.
  (void)remove(D(me()).B(i).Not().I(me()).done(a));
  (void)add(B(me()).D(i).done(a));  // receiver: +B_j D_i Done(a)
  const RequestDecision d = client_.decide(i, skb_.terms().view(a));
  if (d.decision == Decision::kAccept) {
    const SkbResult r = skb_.assert_fact(I(me()).done(a));  // Accept: +I_j Done(a)
    if (r == SkbResult::kPresent) {
      // Already intended for another agent: no new event, so the agree that
      // +I_j Done(a) triggers is sent for this requester here.
      (void)agree(i, a, now_ms);
    } else if (r != SkbResult::kAdded) {
      ++counters_.skb_errors;
    }
    return;
  }
  refuse_reason_[a].assign(d.reason.empty() ? std::string_view{"rejected"} : d.reason);
  (void)add(D(me()).B(i).Not().I(me()).done(a));  // Reject: +D_j B_i ¬I_j Done(a)
}

void SemanticBridge::receive_agree(const AclMessage& msg, std::int64_t now_ms) noexcept {
  bool eval = false;
  std::string_view why;
  const TermRef a = read_subject(msg, eval, why);
  if (a == kNoTerm || eval) {
    not_understood(msg, eval ? std::string_view{"agree to a query"} : why, now_ms);
    return;
  }
  int conv = iai_.find_reply(msg);
  if (conv < 0) conv = iai_.find(ConvRole::kInitiator, msg.sender, a);
  if (conv < 0 || iai_.at(conv).subject != a) {
    ++counters_.stray_replies;
    not_understood(msg, "no open request for this action", now_ms);
    return;
  }
  // Execution may take long: from now on only inform Done or failure close
  // it, within the execution timeout if one is configured.
  iai_.set_agreed(conv);
  iai_.set_deadline(conv, cfg_.execution_timeout_ms > 0 ? now_ms + cfg_.execution_timeout_ms : 0);
  (void)add(B(me()).I(msg.sender).done(a));  // receiver: +B_j I_i Done(a)
  (void)add(B(me()).feasible(a));            // receiver: +B_j Feasible(a)
}

void SemanticBridge::receive_refuse(const AclMessage& msg, std::int64_t now_ms) noexcept {
  bool eval = false;
  std::string_view why;
  const TermRef a = read_subject(msg, eval, why);
  if (a == kNoTerm) {
    not_understood(msg, why, now_ms);
    return;
  }
  int conv = iai_.find_reply(msg);
  if (conv < 0) conv = iai_.find(ConvRole::kInitiator, msg.sender, a);
  if (conv < 0) {
    ++counters_.stray_replies;
    note(msg.performative, msg.sender, true, "refuse matches no conversation", now_ms);
    return;
  }
  iai_.close(conv);
  if (eval) {
    (void)remove(D(me()).done_eval(a));
    client_.query_failed(a);
    return;
  }
  // The request is answered: i no longer believes j holds it (j retracts
  // B_j D_i Done(a) once it refused), so the request precondition
  // ¬B_i B_j D_i Done(a) allows asking again later.
  (void)remove(B(me()).B(msg.sender).D(me()).done(a));
  (void)add(B(me()).Not().I(msg.sender).done(a));  // receiver: +B_j ¬I_i Done(a)
  client_.desire_failed(a, msg.sender, why);
}

void SemanticBridge::receive_failure(const AclMessage& msg, std::int64_t now_ms, bool nu) noexcept {
  int conv = iai_.find_reply(msg);
  bool eval = false;
  std::string_view why;
  TermRef a = kNoTerm;
  if (nu) {
    // not-understood: (performative "reason"); the subject is the conversation's.
    const TermView c = msg.content.root();
    if (c.is_list() && c.size() == 2 && c.child(1).kind() == acl::TermKind::kString) {
      why = c.child(1).text();
    }
    note(msg.performative, msg.sender, true, why.empty() ? std::string_view{"not understood"} : why,
         now_ms);
    if (conv < 0) {
      ++counters_.stray_replies;
      return;
    }
    a = iai_.at(conv).subject;
    eval = iai_.at(conv).opened_by != Performative::kRequest;
  } else {
    a = read_subject(msg, eval, why);
    if (a == kNoTerm) {
      not_understood(msg, why, now_ms);
      return;
    }
    if (conv < 0) conv = iai_.find(ConvRole::kInitiator, msg.sender, a);
    if (conv < 0) {
      ++counters_.stray_replies;
      note(msg.performative, msg.sender, true, "failure matches no conversation", now_ms);
      return;
    }
  }
  skb_.terms().retain(a);  // closing the conversation must not free it mid-way
  iai_.close(conv);
  if (eval) {
    (void)remove(D(me()).done_eval(a));
    client_.query_failed(a);
  } else {
    // The request is over at j (it forgets a): no record of it stays here
    // either, so a later request of a is allowed.
    (void)remove(B(me()).B(msg.sender).D(me()).done(a));
    if (!nu) {
      (void)add(B(me()).Not().I(msg.sender).done(a));  // receiver: +B_j ¬I_i Done(a)
      (void)add(B(me()).Not().feasible(a));            // receiver: +B_j ¬Feasible(a)
    }
    client_.desire_failed(a, msg.sender, why);
  }
  skb_.terms().release(a);
}

void SemanticBridge::receive_cancel(const AclMessage& msg, std::int64_t now_ms) noexcept {
  bool eval = false;
  std::string_view why;
  const TermRef a = read_subject(msg, eval, why);
  if (a == kNoTerm || eval) {
    not_understood(msg, eval ? std::string_view{"cancel of a query"} : why, now_ms);
    return;
  }
  if (pre_bridge(action_kind(skb_.terms().view(a)))) {
    ++counters_.pre_bridge_terms;
    not_understood(msg, "cancel of a term for the Sentry's or Plan Sequencer's filter", now_ms);
    return;
  }
  const AgentId i = msg.sender;
  if (!skb_.holds(B(me()).D(i).done(a))) {
    ++counters_.stray_replies;
    note(msg.performative, i, true, "cancel of nothing requested", now_ms);
    return;
  }
  iai_.close(iai_.find(ConvRole::kResponder, i, a));
  (void)remove(B(me()).D(i).done(a));  // receiver: ¬B_j D_i Done(a)
  // The canceller waits for no outcome any more, so no failure goes to it.
  (void)remove(B(me()).B(i).I(me()).done(a));
  (void)remove(D(me()).B(i).Not().I(me()).done(a));
  (void)remove(B(me()).B(i).Not().I(me()).done(a));
  // "And probably ¬I_j Done(a)": only if no other agent still desires it.
  Pattern others = Pattern::of(B(me()).D(i).done(a));
  others.any_agent_but(1, i);
  if (skb_.any(others) || skb_.holds(D(me()).done(a))) return;
  if (skb_.holds(I(me()).done(a))) {
    (void)remove(I(me()).done(a));
  } else {
    (void)skb_.forget(a);
  }
}

void SemanticBridge::receive_query(const AclMessage& msg, std::int64_t now_ms) noexcept {
  const TermView beta = msg.content.root();
  const OntologyCheck chk = check_proposition(beta);
  if (!chk.ok) {
    not_understood(msg, chk.reason, now_ms);
    return;
  }
  if (pre_bridge(proposition_kind(beta))) {
    ++counters_.pre_bridge_terms;
    not_understood(msg, "alerts are for the Plan Sequencer's filter", now_ms);
    return;
  }
  TermStatusCode st{};
  const TermRef b = skb_.terms().intern(beta, &st);
  const int conv = b == kNoTerm ? -1 : iai_.open_responder(msg, b);
  if (conv < 0) {
    ++counters_.capacity;
    AclMessage out;
    out.performative = Performative::kFailure;
    (void)out.receivers.add(msg.sender);
    Iai::thread_reply_to(msg, out);
    TermWriter w(out.content);
    (void)w.open();
    (void)w.open();
    (void)w.symbol("eval");
    (void)copy_term(beta, w);
    (void)w.close();
    (void)w.string(b == kNoTerm ? "SKB term table full" : "conversation table full");
    (void)w.close();
    if (w.finish() == acl::TermStatus::kOk) (void)transmit(out, kNoTerm, now_ms);
    return;
  }
  (void)add(D(me()).B(me()).eval(b));  // receiver: +D_j B_j Eval(β)
}

void SemanticBridge::answer_query(TermRef beta, std::int64_t now_ms) noexcept {
  TermSlot answer;
  TermWriter w(answer);
  const EvalOutcome out = client_.evaluate(skb_.terms().view(beta), w);
  Formula phi{Predicate::kHolds, false, beta};
  bool known = out != EvalOutcome::kUnknown;
  if (out == EvalOutcome::kAnswer) {
    phi.term = w.finish() == acl::TermStatus::kOk ? skb_.terms().intern(answer.root()) : kNoTerm;
    if (phi.term == kNoTerm || !check_proposition(skb_.terms().view(phi.term)).ok) known = false;
  } else if (out == EvalOutcome::kFalse) {
    phi.negated = true;
  }
  const Fact belief = with_formula(B(me()), phi);
  const bool learnt_before = known && skb_.holds(belief);
  if (known) (void)add(belief);
  for (std::size_t k = 0; k < kConversations; ++k) {
    const int ci = static_cast<int>(k);
    const Conversation c = iai_.at(ci);
    if (!c.used || c.role != ConvRole::kResponder || c.subject != beta ||
        (c.opened_by != Performative::kQueryRef && c.opened_by != Performative::kQueryIf)) {
      continue;
    }
    if (known && add(with_formula(D(me()).B(c.peer), phi))) {
      (void)inform(c.peer, phi, now_ms, ci);  // closes the conversation
      continue;
    }
    AclMessage fail;
    fail.performative = Performative::kFailure;
    (void)fail.receivers.add(c.peer);
    iai_.thread_reply(ci, fail);
    TermWriter fw(fail.content);
    (void)fw.open();
    (void)fw.open();
    (void)fw.symbol("eval");
    (void)copy_term(skb_.terms().view(beta), fw);
    (void)fw.close();
    (void)fw.string("cannot evaluate");
    (void)fw.close();
    if (fw.finish() == acl::TermStatus::kOk) (void)transmit(fail, beta, now_ms);
    iai_.close(ci);
  }
  (void)remove(D(me()).B(me()).eval(beta));
  // The answer was computed for the querier, not learnt: keep the SKB small.
  if (known && !learnt_before) (void)remove(belief);
}

void SemanticBridge::peer_gave_up(AgentId j, TermRef a, bool eval, std::string_view why,
                                  std::int64_t now_ms) noexcept {
  note(Performative::kFailure, j, true, why, now_ms);
  if (eval) {
    (void)remove(D(me()).done_eval(a));
    client_.query_failed(a);
    return;
  }
  // j may still act on a request it got but never answered: cancel it first.
  (void)cancel(j, a, now_ms);
  (void)remove(B(me()).B(j).D(me()).done(a));
  (void)add(B(me()).Not().I(j).done(a));
  (void)add(B(me()).Not().feasible(a));
  client_.desire_failed(a, j, why);
}

// ---- triggers ----

void SemanticBridge::on_event(const Event& e, std::int64_t now_ms) noexcept {
  now_ms_ = now_ms;
  switch (e.kind) {
    case EventKind::kAsserted: on_asserted(e.fact, now_ms); return;
    case EventKind::kRetracted: on_retracted(e.fact, now_ms); return;
    case EventKind::kConversationExpired:
      ++counters_.expired;
      if (e.performative == Performative::kRequest) {
        peer_gave_up(e.peer, e.fact.term, false,
                     skb_.holds(B(me()).I(e.peer).done(e.fact.term)) ? "execution timeout"
                                                                      : "reply-by passed",
                     now_ms);
      } else if (e.performative == Performative::kQueryRef || e.performative == Performative::kQueryIf) {
        peer_gave_up(e.peer, e.fact.term, true, "reply-by passed", now_ms);
      }
      return;
    case EventKind::kSendFailed:
      note(e.performative, e.peer, false, "peer inbox stayed full", now_ms);
      if (e.performative == Performative::kRequest) {
        // Never delivered: nothing to cancel at j.
        (void)remove(B(me()).B(e.peer).D(me()).done(e.fact.term));
        iai_.close(iai_.find(ConvRole::kInitiator, e.peer, e.fact.term));
        (void)add(B(me()).Not().I(e.peer).done(e.fact.term));
        (void)add(B(me()).Not().feasible(e.fact.term));
        client_.desire_failed(e.fact.term, e.peer, "peer inbox stayed full");
      } else if (e.performative == Performative::kQueryRef ||
                 e.performative == Performative::kQueryIf) {
        iai_.close(iai_.find(ConvRole::kInitiator, e.peer, e.fact.term));
        (void)remove(D(me()).done_eval(e.fact.term));
        client_.query_failed(e.fact.term);
      }
      return;
  }
}

void SemanticBridge::on_asserted(const Fact& f, std::int64_t now_ms) noexcept {
  const AgentId self = me();
  const Modal& p0 = f.prefix[0];
  if (f.depth == 0 || p0.agent != self || p0.negated) return;
  const TermRef a = f.term;

  // inform trigger +D_i B_j φ (j ≠ i); and +D_j B_j Eval(β): evaluate and answer.
  if (f.depth == 2 && p0.op == Modality::kDesire && f.prefix[1].op == Modality::kBelief &&
      !f.prefix[1].negated && f.pred != Predicate::kAgent) {
    if (!skb_.holds(f)) return;  // the trigger was withdrawn before we got to it
    if (f.prefix[1].agent == self && f.eval && f.pred == Predicate::kHolds) {
      answer_query(a, now_ms);
    } else if (f.prefix[1].agent != self && !f.eval) {
      // Nothing re-triggers a desire left behind (a later +B_i φ does not),
      // so one that could not be acted on now is dropped rather than left to
      // pin its term; the refusal is counted and logged by inform().
      if (!inform(f.prefix[1].agent, Formula{f.pred, f.pred_negated, a}, now_ms).sent()) {
        (void)remove(f);
      }
    }
    return;
  }
  // refuse trigger +D_i B_j ¬I_i Done(a).
  if (f.depth == 3 && p0.op == Modality::kDesire && f.prefix[1].op == Modality::kBelief &&
      f.prefix[1].negated && f.prefix[2].op == Modality::kIntention && f.prefix[2].agent == self &&
      f.pred == Predicate::kDone && !f.eval) {
    if (!skb_.holds(f)) return;
    const AgentId j = f.prefix[1].agent;
    const bool sent = refuse(j, a, refuse_reason_[a].view(), now_ms).sent();
    refuse_reason_[a].clear();
    if (sent) {
      // The desire to let j know is satisfied, and j's request is answered.
      (void)remove(f);
      (void)remove(B(self).D(j).done(a));
      // Nothing else to do with a: forget it, including the refuse's own
      // B_i B_j ¬I_i Done(a), so that a refused action costs no SKB room and
      // a later request of it is answered afresh.
      Pattern others = Pattern::of(B(self).D(self).done(a));
      others.any_agent(1);
      if (!skb_.holds(I(self).done(a)) && !skb_.holds(D(self).done(a)) && !skb_.any(others)) {
        (void)skb_.forget(a);
      }
    }
    return;
  }
  if (f.depth != 1 || f.pred != Predicate::kDone || f.pred_negated) {
    // +B_i p for a plain proposition: parked actions may now be translatable.
    if (f.depth == 1 && p0.op == Modality::kBelief && f.pred == Predicate::kHolds &&
        !f.pred_negated && !f.eval) {
      client_.belief_added(a);
    }
    return;
  }
  if (p0.op == Modality::kDesire) {
    if (!skb_.holds(f)) return;
    if (f.eval) {
      // query trigger +D_i Done(Eval(β)).
      // A pattern (pose p1) asks for a value: query-ref; a whole proposition
      // (at robot "Ana's office") asks yes or no: query-if.
      const AgentId j = capable_peer(a, true);
      const Performative kind = is_query_pattern(skb_.terms().view(a)) ? Performative::kQueryRef
                                                                        : Performative::kQueryIf;
      const ActResult r = query(j, a, kind, now_ms);
      if (!r.sent()) {
        (void)remove(f);
        client_.query_failed(a);
      }
      return;
    }
    // request trigger +D_i Done(a): delegate to an agent believed capable,
    // or, when this agent can do it itself, intend it.
    if (client_.can_do(skb_.terms().view(a))) {
      (void)add(I(self).done(a));
      return;
    }
    const AgentId j = capable_peer(a, false);
    const ActResult r = request(j, a, now_ms);
    if (!r.sent()) client_.desire_failed(a, j, r.reason);
    return;
  }
  if (p0.op == Modality::kIntention) {
    if (!skb_.holds(f)) return;
    // agree trigger +I_i Done(a), for every j with B_i D_j Done(a).
    acl::AgentSet<kConversations> requesters;
    Pattern p = Pattern::of(B(self).D(self).done(a));
    p.any_agent_but(1, self);
    collect_agents(skb_, p, 1, requesters);
    for (AgentId j : requesters) {
      if (!skb_.holds(B(self).B(j).I(self).done(a))) (void)agree(j, a, now_ms);
    }
    client_.intention_adopted(a);
  }
}

void SemanticBridge::on_retracted(const Fact& f, std::int64_t now_ms) noexcept {
  const AgentId self = me();
  if (f.depth != 1 || f.prefix[0].agent != self || f.pred != Predicate::kDone || f.pred_negated ||
      f.eval) {
    return;
  }
  const TermRef a = f.term;
  if (f.prefix[0].op == Modality::kDesire) {
    if (skb_.holds(f)) return;  // re-adopted meanwhile
    // cancel trigger -D_i Done(a): to every j we asked.
    acl::AgentSet<kConversations> asked;
    Pattern p = Pattern::of(B(self).B(self).D(self).done(a));
    p.any_agent_but(1, self);
    collect_agents(skb_, p, 1, asked);
    for (AgentId j : asked) (void)cancel(j, a, now_ms);
    client_.desire_dropped(a);
    if (!skb_.holds(I(self).done(a))) (void)skb_.forget(a);
    return;
  }
  if (f.prefix[0].op == Modality::kIntention) {
    if (skb_.holds(f)) return;
    client_.intention_dropped(a);
    // failure trigger ¬I_i Done(a): to every j who believes we intend it.
    acl::AgentSet<kConversations> waiting;
    Pattern p = Pattern::of(B(self).B(self).I(self).done(a));
    p.any_agent_but(1, self);
    collect_agents(skb_, p, 1, waiting);
    for (AgentId j : waiting) (void)failure(j, a, fail_reason_[a].view(), now_ms);
    fail_reason_[a].clear();
    for (std::size_t k = 0; k < kConversations; ++k) {
      const Conversation& c = iai_.at(static_cast<int>(k));
      if (c.used && c.role == ConvRole::kResponder && c.subject == a) iai_.close(static_cast<int>(k));
    }
    if (!skb_.holds(D(self).done(a))) (void)skb_.forget(a);
  }
}

Translation SemanticBridge::translate(TermRef a, SkillKind kind, SkillParams& out,
                                      TermSlot& query) const noexcept {
  const TermView v = skb_.terms().view(a);
  out = SkillParams{};
  out.action = action_kind(v);
  out.term = v;
  auto ask = [&query](std::string_view head, TermView place) {
    TermWriter w(query);
    return write_query(w, head, place) == acl::TermStatus::kOk ? Translation::kNeedInfo
                                                               : Translation::kInvalid;
  };
  auto set_label = [&out](TermView t) { return out.label.assign(t.text()); };
  // The destination of a move: go-to's place, or the last place of a path.
  TermView place;
  switch (out.action) {
    case ActionKind::kGoTo: place = v.child(1); break;
    case ActionKind::kFollowPath:
    case ActionKind::kConfirmRoute: place = v.child(v.size() - 1U); break;
    case ActionKind::kOpenDoor:
      return set_label(v.child(1)) ? Translation::kReady : Translation::kInvalid;
    case ActionKind::kStop:
    case ActionKind::kPlan:
    case ActionKind::kExecutePlan: return Translation::kReady;
    case ActionKind::kInhibit:
    case ActionKind::kResume:  // filters' business, never a skill unit's
    case ActionKind::kUnknown: return Translation::kInvalid;
  }
  if (kind == SkillKind::kHuman) {
    // A person needs words: a string place already is; a symbol (p1) needs
    // its (label p1 "Peter's office") from the World Modeller.
    if (place.kind() == acl::TermKind::kString) {
      return set_label(place) ? Translation::kReady : Translation::kInvalid;
    }
    const TermView label = believed("label", place);
    if (!label.valid()) return ask("label", place);
    return label.child(2).kind() == acl::TermKind::kString && set_label(label.child(2))
               ? Translation::kReady
               : Translation::kInvalid;
  }
  if (out.action == ActionKind::kConfirmRoute) return Translation::kInvalid;  // people confirm
  const TermView pose = believed("pose", place);
  if (!pose.valid()) return ask("pose", place);
  const auto x = number_of(pose.child(2));
  const auto y = number_of(pose.child(3));
  const auto phi = number_of(pose.child(4));
  if (!x || !y || !phi) return Translation::kInvalid;
  out.has_pose = true;
  out.x_m = *x;
  out.y_m = *y;
  out.phi_rad = *phi;
  return Translation::kReady;
}

}  // namespace marca::agents::cas
