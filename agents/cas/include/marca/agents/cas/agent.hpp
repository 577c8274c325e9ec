// CasAgent: the Common Agent Structure composed (IAI + Semantic Bridge + SKB +
// Smart Selector + skill units), all inline, with step(now_ms) for the task
// table. One step: retries and reply-by timeouts, drain the inbox (bounded, and
// only while the event queue has room), process SKB events (bounded), step the
// active skill unit, report Done or failure. A concrete agent derives from it
// and provides capabilities, skill units, its accept/reject policy and the
// propositions it answers queries about (see docs/cas.md).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "marca/rt/task.hpp"
#include "marca/agents/cas/bridge.hpp"
#include "marca/agents/cas/iai.hpp"
#include "marca/agents/cas/selector.hpp"
#include "marca/agents/cas/skb.hpp"
#include "marca/agents/cas/skill_unit.hpp"

namespace marca::agents::cas {

inline constexpr std::size_t kCapabilities = 8;

struct AgentCounters {
  std::uint32_t steps{0};
  std::uint32_t events{0};
  std::uint32_t inbox_deferred{0};  // steps that left messages in the bus for lack of event room
  std::uint32_t skill_started{0};
  std::uint32_t skill_done{0};
  std::uint32_t skill_failed{0};
  std::uint32_t parked{0};
  std::uint32_t park_full{0};
  std::uint32_t subgoal_full{0};
  std::uint32_t busy_rejections{0};
  std::uint32_t unit_switches{0};     // reselection replaced the running unit
  std::uint32_t switch_deferred{0};   // reselection wanted a unit whose parameters were missing
};

class CasAgent : public BridgeClient {
 public:
  CasAgent(MessagePort& port, AgentId me) noexcept;
  CasAgent(const CasAgent&) = delete;
  CasAgent& operator=(const CasAgent&) = delete;
  ~CasAgent() override = default;

  // `now_ms` is UTC milliseconds since the epoch (it stamps :X-timestamp and
  // :reply-by); it must not go backwards.
  void step(std::int64_t now_ms) noexcept;
  // For the executive's task table (rt::make_task<&CasAgent::step_task>): the
  // loop's monotonic time plus the UTC offset taken once at start-up.
  void step_task(rt::TaskContext& tc) noexcept {
    step(tc.now_ns() / 1'000'000 + utc_offset_ms_);
    tc.alive();
  }
  void set_utc_offset_ms(std::int64_t offset_ms) noexcept { utc_offset_ms_ = offset_ms; }

  // ---- set-up (before the loop starts; each returns false when full/invalid) ----
  [[nodiscard]] bool add_skill_unit(SkillUnit& unit) noexcept;
  void set_selector(SmartSelector& selector) noexcept { selector_ = &selector; }
  // The selector in use (the agent's own rule until set_selector()).
  [[nodiscard]] SmartSelector& selector() const noexcept { return *selector_; }
  void configure(const BridgeConfig& cfg) noexcept { bridge_.configure(cfg); }
  // While a unit runs, ask the selector again every `period_ms` (0: never):
  // the paper's Smart Selector picks the best unit "at each instant". The
  // selector gets the transition's reward; a different choice replaces the
  // running unit when its parameters are at hand.
  void set_reselect_period_ms(std::int64_t period_ms) noexcept { reselect_period_ms_ = period_ms; }
  // Agent(me, (head)) and Agent(me, Eval((head))).
  [[nodiscard]] bool add_capability(std::string_view action_head) noexcept;
  [[nodiscard]] bool add_evaluation(std::string_view proposition_head) noexcept;
  // B_me Agent(peer, (head)) / B_me Agent(peer, Eval((head))).
  [[nodiscard]] bool believe_capable(AgentId peer, std::string_view head, bool eval = false) noexcept;

  // ---- mental-state entry points for the agent's own logic ----
  // B_me p for an ontology proposition.
  [[nodiscard]] bool believe(acl::TermView proposition) noexcept;
  // +D_me Done(a): triggers a request to a capable agent (or intending it).
  [[nodiscard]] TermRef desire(acl::TermView action) noexcept;
  // -D_me Done(a): triggers cancel to whoever was asked.
  [[nodiscard]] bool drop_desire(TermRef action) noexcept;
  // +D_me Done(Eval(β)): triggers a query.
  [[nodiscard]] TermRef want_to_know(acl::TermView beta) noexcept;
  // A desire adopted to serve intention `parent`; dropping `parent` drops it.
  [[nodiscard]] TermRef adopt_subgoal(TermRef parent, acl::TermView child) noexcept;
  // The agent's own intention `a` is achieved / has failed.
  void complete_intention(TermRef a) noexcept;
  void fail_intention(TermRef a, std::string_view why) noexcept;
  // The running unit gave its action up outside its step() (the agent saw it
  // first): the Smart Selector gets the unit's closing reward, as for a
  // kFailed step, then the intention fails with `why`.
  void fail_active(std::string_view why) noexcept;

  // ---- inspection ----
  [[nodiscard]] AgentId id() const noexcept { return iai_.me(); }
  [[nodiscard]] Skb& skb() noexcept { return skb_; }
  [[nodiscard]] const Skb& skb() const noexcept { return skb_; }
  [[nodiscard]] SemanticBridge& bridge() noexcept { return bridge_; }
  [[nodiscard]] const SemanticBridge& bridge() const noexcept { return bridge_; }
  [[nodiscard]] Iai& iai() noexcept { return iai_; }
  [[nodiscard]] const Iai& iai() const noexcept { return iai_; }
  [[nodiscard]] const SelectorLog& selector_log() const noexcept { return selector_log_; }
  [[nodiscard]] const AgentCounters& counters() const noexcept { return counters_; }
  // The action being executed by a skill unit, or kNoTerm.
  [[nodiscard]] TermRef active_action() const noexcept { return active_.action; }
  [[nodiscard]] const SkillUnit* active_unit() const noexcept;
  [[nodiscard]] std::size_t parked_count() const noexcept;
  [[nodiscard]] std::size_t subgoal_count() const noexcept;
  // Nothing left to do this instant: no event, no queued send, inbox empty.
  [[nodiscard]] bool idle() const noexcept;
  // False once any capacity overflow broke the semantics (events, SKB, terms).
  [[nodiscard]] bool healthy() const noexcept;

  // ---- BridgeClient: defaults a concrete agent may override ----
  [[nodiscard]] bool can_do(acl::TermView action) const noexcept override;
  [[nodiscard]] bool can_evaluate(acl::TermView beta) const noexcept override;
  // Accept when capable, Feasible(a) and not busy with another action.
  [[nodiscard]] RequestDecision decide(AgentId from, acl::TermView action) noexcept override;
  [[nodiscard]] bool preconditions(acl::TermView) noexcept override { return true; }
  // Answers from the SKB: the believed (<head> <name> ...) matching β.
  [[nodiscard]] EvalOutcome evaluate(acl::TermView beta, acl::TermWriter& answer) noexcept override;
  void intention_adopted(TermRef action) noexcept override;
  void intention_dropped(TermRef action) noexcept override;
  void desire_achieved(TermRef action, AgentId by) noexcept override;
  void desire_failed(TermRef action, AgentId by, std::string_view why) noexcept override;
  void desire_dropped(TermRef action) noexcept override;
  void belief_added(TermRef proposition) noexcept override;
  void query_failed(TermRef beta) noexcept override;

 protected:
  // Hands the running action over to another of this agent's units (the
  // agent's own decision, e.g. offering the person the wheel): the running
  // unit is cancelled and `unit` started with the action's parameters. False
  // when nothing runs, the unit is not this agent's or does not handle the
  // action, or its parameters need information first (the running unit goes on).
  [[nodiscard]] bool switch_unit(const SkillUnit& unit) noexcept;
  // Feasible(a) now (e.g. the door is not locked, the battery is not critical).
  [[nodiscard]] virtual bool feasible(acl::TermView) noexcept { return true; }
  // The discrete state the Smart Selector decides on.
  [[nodiscard]] virtual SelectorState selector_state() noexcept { return {}; }
  // Every subgoal of `parent` done: by default the parent is achieved.
  virtual void on_subgoal_done(TermRef parent, TermRef child) noexcept;
  // A desire of this agent (not a subgoal) was achieved or given up by `by`.
  virtual void on_desire_achieved(TermRef, AgentId) noexcept {}
  virtual void on_desire_failed(TermRef, AgentId, std::string_view) noexcept {}
  // Reward of a finished skill unit run, fed to the selector.
  [[nodiscard]] virtual double skill_reward(bool done) noexcept { return done ? 1.0 : -1.0; }
  // Reward of one reselection period of a still-running unit.
  [[nodiscard]] virtual double step_reward() noexcept { return 0.0; }

  [[nodiscard]] std::int64_t now_ms() const noexcept { return now_ms_; }
  // Starts a unit for `a` (selector, translation, maybe parking).
  void execute(TermRef a) noexcept;

 private:
  struct Active {
    TermRef action{kNoTerm};
    std::uint8_t unit{0xFF};
    SelectorState state{};
  };
  struct Parked {
    bool used{false};
    TermRef action{kNoTerm};
    TermRef query{kNoTerm};
    std::uint8_t unit{0xFF};
  };
  struct Subgoal {
    bool used{false};
    TermRef parent{kNoTerm};
    TermRef child{kNoTerm};
  };

  void process_events(std::size_t budget) noexcept;
  void step_unit() noexcept;
  void maybe_reselect() noexcept;
  [[nodiscard]] std::array<bool, kSkillUnits> eligible_for(ActionKind kind) const noexcept;
  void start_unit(TermRef a, std::uint8_t unit, const SkillParams& params) noexcept;
  // Tries translating a parked or new action for `unit`; true when it started.
  bool translate_and_start(TermRef a, std::uint8_t unit) noexcept;
  void unpark(std::size_t k) noexcept;
  [[nodiscard]] TermRef parent_of(TermRef child) const noexcept;
  void unlink_subgoal(TermRef child) noexcept;
  bool has_kind(const std::array<TermRef, kCapabilities>& list, acl::TermView t) const noexcept;
  bool add_kind(std::array<TermRef, kCapabilities>& list, std::string_view head, bool eval) noexcept;

  Skb skb_{};
  Iai iai_;
  SemanticBridge bridge_;
  RuleSelector default_selector_{};
  SmartSelector* selector_{&default_selector_};
  SelectorLog selector_log_{};
  std::array<SkillUnit*, kSkillUnits> units_{};
  std::array<TermRef, kCapabilities> capabilities_{};
  std::array<TermRef, kCapabilities> evaluations_{};
  Active active_{};
  std::array<Parked, kParkedActions> parked_{};
  std::array<Subgoal, kSubgoals> subgoals_{};
  AgentCounters counters_{};
  std::int64_t now_ms_{0};
  std::int64_t utc_offset_ms_{0};
  std::int64_t reselect_period_ms_{0};
  std::int64_t next_reselect_ms_{0};
};

}  // namespace marca::agents::cas
