// Plan Sequencer Agent (lane 0): runs an (execute-plan A1 ... An) step by step,
// each step a subgoal requested from the agent capable of it, and reports the
// plan's Done or failure to the Planner. It also blocks the vehicle on a Sentry
// alert: blocked() is read by the controller's safety path every cycle, the
// running step is cancelled and (stop) requested; the block holds until every
// alert cleared and the user resumed. docs/plan-sequencer.md.
#pragma once

#include <cstdint>
#include <string_view>

#include "marca/acl/text.hpp"
#include "marca/agents/cas/agent.hpp"

namespace marca::agents::plan_sequencer {

// Alerts the Sentry sends as inform (alert <name>) and clears with
// inform (alert-cleared <name>). "obstacle" is not here on purpose: the Sentry's
// stopping-distance reflex releases by itself and must not need a resume.
enum class Alert : std::uint8_t {
  kCollision, kBatteryCritical, kDeviceFault, kLaserStale, kLaserStuck, kPersonStop, kOther,
};
inline constexpr std::size_t kAlertKinds = 7;
[[nodiscard]] std::string_view to_string(Alert a) noexcept;
// nullopt-like: false when the name is not a blocking alert.
[[nodiscard]] bool parse_alert(std::string_view name, Alert& out) noexcept;

struct SequencerCounters {
  std::uint32_t plans_started{0};
  std::uint32_t plans_done{0};
  std::uint32_t plans_failed{0};
  std::uint32_t steps_requested{0};
  std::uint32_t steps_done{0};
  std::uint32_t alerts{0};
  std::uint32_t alerts_ignored{0};   // non-blocking alerts (obstacle)
  std::uint32_t alerts_cleared{0};
  std::uint32_t resumes_agreed{0};
  std::uint32_t resumes_refused{0};
  std::uint32_t idle_unblocks{0};    // blocks that ended with their alerts: no plan was interrupted
  std::uint32_t malformed{0};        // alert/resume messages with bad content
  std::uint32_t reply_send_failed{0};
};

class PlanSequencer;

namespace detail {
// Takes alerts, alert clears and (resume) out of the inbox before the Semantic
// Bridge (they are outside the CAS ontology). Base-from-member, as the Sentry.
class SequencerPort final : public cas::MessagePort {
 public:
  SequencerPort(cas::MessagePort& inner, PlanSequencer& owner) noexcept : inner_(inner), owner_(owner) {}
  [[nodiscard]] acl::SendResult send(const acl::AclMessage& m) noexcept override { return inner_.send(m); }
  [[nodiscard]] bool receive(acl::AgentId me, acl::AclMessage& out) noexcept override;
  [[nodiscard]] std::string_view name_of(acl::AgentId id) const noexcept override { return inner_.name_of(id); }

 private:
  cas::MessagePort& inner_;
  PlanSequencer& owner_;
};
struct SequencerPortHolder {
  SequencerPort filter_port;
};
}  // namespace detail

class PlanSequencer final : private detail::SequencerPortHolder, public cas::CasAgent {
 public:
  // `nav` does go-to/follow-path/stop, `manipulation` open-door/confirm-route.
  PlanSequencer(cas::MessagePort& port, acl::AgentId me, acl::AgentId nav,
                acl::AgentId manipulation) noexcept;

  // One cycle: the CAS step, then the blocking work the alerts asked for.
  void step(std::int64_t now_ms) noexcept;
  void step_task(rt::TaskContext& tc) noexcept {
    step(tc.now_ns() / 1'000'000 + utc_offset_ms_);
    tc.alive();
  }
  void set_utc_offset_ms(std::int64_t ms) noexcept {
    utc_offset_ms_ = ms;
    CasAgent::set_utc_offset_ms(ms);
  }

  // The safety path reads this every cycle: true means command zero speed.
  [[nodiscard]] bool blocked() const noexcept { return blocked_; }
  // The alert that blocked the vehicle (the first one), valid while blocked.
  [[nodiscard]] std::string_view block_reason() const noexcept { return block_reason_.view(); }
  [[nodiscard]] bool alert_active() const noexcept { return active_alerts_ != 0; }
  // The plan being executed (kNoTerm when idle) and the index of its step.
  [[nodiscard]] cas::TermRef plan() const noexcept { return plan_; }
  [[nodiscard]] std::size_t step_index() const noexcept { return step_; }
  [[nodiscard]] cas::TermRef current_step() const noexcept { return child_; }
  [[nodiscard]] const SequencerCounters& sequencer_counters() const noexcept { return counters_; }

  [[nodiscard]] bool intercept(const acl::AclMessage& msg) noexcept;

 protected:
  [[nodiscard]] cas::RequestDecision decide(acl::AgentId from, acl::TermView a) noexcept override;
  void intention_adopted(cas::TermRef a) noexcept override;
  void intention_dropped(cas::TermRef a) noexcept override;
  void on_subgoal_done(cas::TermRef parent, cas::TermRef child) noexcept override;
  void desire_failed(cas::TermRef a, acl::AgentId by, std::string_view why) noexcept override;

 private:
  void request_step() noexcept;
  void reply(const acl::AclMessage& to, acl::Performative p, std::string_view reason) noexcept;
  void reset() noexcept;

  cas::TermRef plan_{cas::kNoTerm};
  cas::TermRef child_{cas::kNoTerm};
  std::size_t step_{0};
  std::size_t steps_{0};
  bool blocked_{false};
  bool stop_wanted_{false};      // send (stop) and cancel the step at the next step()
  bool resume_wanted_{false};    // re-request the interrupted step
  std::uint8_t active_alerts_{0};  // bit per Alert
  acl::BoundedText<32> block_reason_{};
  acl::BoundedText<64> fail_text_{};  // failure reason handed to the CAS (kept as a view)
  cas::TermSlot stop_term_{};
  std::int64_t utc_offset_ms_{0};
  std::int64_t last_now_ms_{0};
  acl::AclMessage out_{};
  SequencerCounters counters_{};
};

}  // namespace marca::agents::plan_sequencer
