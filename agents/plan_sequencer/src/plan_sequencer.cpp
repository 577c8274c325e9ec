// Plan Sequencer: one subgoal at a time under the (execute-plan ...) intention;
// the Semantic Bridge carries requests, cancels and failures between agents.
#include "marca/agents/plan_sequencer/plan_sequencer.hpp"

namespace marca::agents::plan_sequencer {
namespace {
using acl::AclMessage;
using acl::Performative;
using acl::TermView;
using cas::kNoTerm;
using cas::TermRef;

constexpr std::string_view kAlertNames[kAlertKinds] = {
    "collision", "battery-critical", "device-fault", "laser-stale", "laser-stuck", "person-stop", "other",
};
std::uint8_t bit(Alert a) noexcept { return static_cast<std::uint8_t>(1U << static_cast<unsigned>(a)); }
}  // namespace

std::string_view to_string(Alert a) noexcept {
  const auto i = static_cast<std::size_t>(a);
  return i < kAlertKinds ? kAlertNames[i] : "?";
}

bool parse_alert(std::string_view name, Alert& out) noexcept {
  if (name == "obstacle") return false;
  for (std::size_t k = 0; k + 1 < kAlertKinds; ++k) {
    if (name == kAlertNames[k]) {
      out = static_cast<Alert>(k);
      return true;
    }
  }
  out = Alert::kOther;  // an alert we do not know still blocks: the safe reading
  return true;
}

namespace detail {
bool SequencerPort::receive(acl::AgentId me, AclMessage& out) noexcept {
  for (std::size_t k = 0; k < 8; ++k) {  // bounded: one inbox drain at most
    if (!inner_.receive(me, out)) return false;
    if (!owner_.intercept(out)) return true;
  }
  return false;
}
}  // namespace detail

PlanSequencer::PlanSequencer(cas::MessagePort& port, acl::AgentId me, acl::AgentId nav,
                             acl::AgentId manipulation) noexcept
    : detail::SequencerPortHolder{detail::SequencerPort(port, *this)},
      CasAgent(filter_port, me) {
  (void)add_capability("execute-plan");
  (void)believe_capable(nav, "go-to");
  (void)believe_capable(nav, "follow-path");
  (void)believe_capable(nav, "stop");
  (void)believe_capable(manipulation, "open-door");
  (void)believe_capable(manipulation, "confirm-route");
  acl::TermWriter w(stop_term_);
  (void)cas::write_stop(w);
  (void)w.finish();
}

void PlanSequencer::step(std::int64_t now_ms) noexcept {
  last_now_ms_ = now_ms;
  CasAgent::step(now_ms);
  if (stop_wanted_) {
    stop_wanted_ = false;
    if (child_ != kNoTerm) {
      // Dropping the desire sends the cancel down the chain (Table 1 cancel).
      const TermRef c = child_;
      child_ = kNoTerm;
      (void)drop_desire(c);
    }
    (void)desire(stop_term_.root());
  }
  if (resume_wanted_) {
    resume_wanted_ = false;
    if (plan_ != kNoTerm && child_ == kNoTerm && step_ < steps_) request_step();
  }
}

cas::RequestDecision PlanSequencer::decide(acl::AgentId from, TermView a) noexcept {
  if (blocked_) return {cas::Decision::kReject, "vehicle blocked by an alert"};
  if (plan_ != kNoTerm) return {cas::Decision::kReject, "already executing a plan"};
  return CasAgent::decide(from, a);
}

void PlanSequencer::intention_adopted(TermRef a) noexcept {
  const TermView t = skb().terms().view(a);
  if (cas::action_kind(t) != cas::ActionKind::kExecutePlan) {
    CasAgent::intention_adopted(a);
    return;
  }
  plan_ = a;
  step_ = 0;
  steps_ = t.size() - 1;
  child_ = kNoTerm;
  ++counters_.plans_started;
  request_step();
}

void PlanSequencer::request_step() noexcept {
  const TermView t = skb().terms().view(plan_);
  child_ = adopt_subgoal(plan_, t.child(step_ + 1));
  if (child_ == kNoTerm) {
    ++counters_.plans_failed;
    fail_intention(plan_, "cannot hold the plan step");
    return;
  }
  ++counters_.steps_requested;
}

void PlanSequencer::on_subgoal_done(TermRef parent, TermRef child) noexcept {
  if (parent != plan_) {
    CasAgent::on_subgoal_done(parent, child);
    return;
  }
  ++counters_.steps_done;
  child_ = kNoTerm;
  ++step_;
  if (step_ >= steps_) {
    ++counters_.plans_done;
    complete_intention(plan_);  // informs (done (execute-plan ...)) to the Planner
    return;
  }
  if (!blocked_) request_step();  // else the resume re-requests it
}

void PlanSequencer::desire_failed(TermRef a, acl::AgentId by, std::string_view why) noexcept {
  if (skb().terms().find(stop_term_.root()) == a) {
    (void)drop_desire(a);  // nobody could stop: blocked() still holds the chair
    return;
  }
  if (a == child_ && blocked_) {
    // The step was stopped under us by the block: keep the plan, retry it on resume.
    child_ = kNoTerm;
    (void)drop_desire(a);
    return;
  }
  if (a == child_) {
    child_ = kNoTerm;
    ++counters_.plans_failed;
  }
  // The CAS keeps the reason as a view until the failure goes out; `why` may
  // point into a message buffer that the next message overwrites.
  fail_text_.clear();
  (void)fail_text_.assign(why.substr(0, fail_text_.kCapacity));
  CasAgent::desire_failed(a, by, fail_text_.view());  // the plan fails upwards with the reason
}

void PlanSequencer::intention_dropped(TermRef a) noexcept {
  CasAgent::intention_dropped(a);  // drops the step's desire: cancel to its agent
  if (a == plan_) reset();
}

void PlanSequencer::reset() noexcept {
  plan_ = kNoTerm;
  child_ = kNoTerm;
  step_ = 0;
  steps_ = 0;
  resume_wanted_ = false;
}

bool PlanSequencer::intercept(const AclMessage& msg) noexcept {
  const TermView c = msg.content.root();
  const std::string_view head = cas::head_of(c);
  if (msg.performative == Performative::kInform && head == "alert") {
    Alert a{};
    const TermView name = c.child(1);
    if (!name.valid()) ++counters_.malformed;
    if (!parse_alert(name.valid() ? name.text() : std::string_view{"other"}, a)) {
      ++counters_.alerts_ignored;
      return true;
    }
    ++counters_.alerts;
    active_alerts_ = static_cast<std::uint8_t>(active_alerts_ | bit(a));
    if (!blocked_) (void)block_reason_.assign(to_string(a));
    blocked_ = true;  // the safety path sees it this very cycle
    stop_wanted_ = true;
    resume_wanted_ = false;
    return true;
  }
  if (msg.performative == Performative::kInform && head == "alert-cleared") {
    Alert a{};
    const TermView name = c.child(1);
    if (!name.valid()) {
      ++counters_.malformed;
      return true;  // a clear we cannot read clears nothing
    }
    if (parse_alert(name.text(), a)) {
      active_alerts_ = static_cast<std::uint8_t>(active_alerts_ & ~bit(a));
      ++counters_.alerts_cleared;
    }
    // Nothing was interrupted (no plan ran): there is nothing for the person
    // to resume, the block ends with the last alert (start-up: no scan yet,
    // drives still enabling).
    if (active_alerts_ == 0 && blocked_ && plan_ == kNoTerm) {
      blocked_ = false;
      block_reason_.clear();
      ++counters_.idle_unblocks;
    }
    return true;
  }
  if (head == "resume" && msg.performative == Performative::kRequest) {
    if (!blocked_) {
      ++counters_.resumes_refused;
      reply(msg, Performative::kRefuse, "not blocked");
    } else if (active_alerts_ != 0) {
      ++counters_.resumes_refused;
      reply(msg, Performative::kRefuse, "alert still active");
    } else {
      ++counters_.resumes_agreed;
      blocked_ = false;
      block_reason_.clear();
      resume_wanted_ = true;
      reply(msg, Performative::kAgree, {});
      reply(msg, Performative::kInform, {});
    }
    return true;
  }
  if (head == "resume" && msg.performative == Performative::kCancel) return true;
  return false;
}

void PlanSequencer::reply(const AclMessage& to, Performative p, std::string_view reason) noexcept {
  out_.clear();
  out_.performative = p;
  (void)out_.receivers.add(to.sender);
  cas::Iai::thread_reply_to(to, out_);
  acl::TermWriter w(out_.content);
  if (p == Performative::kRefuse) {  // ((resume) "reason"), as the CAS refuses
    (void)w.open();
    (void)w.open();
    (void)w.symbol("resume");
    (void)w.close();
    (void)w.string(reason);
    (void)w.close();
  } else if (p == Performative::kInform) {  // (done (resume))
    (void)w.open();
    (void)w.symbol("done");
    (void)w.open();
    (void)w.symbol("resume");
    (void)w.close();
    (void)w.close();
  } else {
    (void)w.open();
    (void)w.symbol("resume");
    (void)w.close();
  }
  if (w.finish() != acl::TermStatus::kOk) out_.content.clear();
  if (!cas::accepted(iai().send(out_, last_now_ms_))) ++counters_.reply_send_failed;
}

}  // namespace marca::agents::plan_sequencer
