// Semantic Bridge: the meaning of the communicative acts (the paper's Table 1).
// Before sending it checks the act's preconditions against the SKB (a send
// whose preconditions fail is refused with a reason and counted); on send it
// applies the sender's effects, on receipt the receiver's. SKB events are the
// triggers: +D_i B_j φ sends inform, +D_i Done(a) request, +I_i Done(a) agree,
// +D_i B_j ¬I_i Done(a) refuse, -D_i Done(a) cancel, -I_i Done(a) failure,
// +D_i Done(Eval(β)) query. It also translates an action into skill-unit
// parameters, asking the World Modeller for what the SKB lacks.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "marca/acl/message.hpp"
#include "marca/agents/cas/iai.hpp"
#include "marca/agents/cas/ontology.hpp"
#include "marca/agents/cas/skb.hpp"
#include "marca/agents/cas/skill_unit.hpp"

namespace marca::agents::cas {

struct [[nodiscard]] ActResult {
  enum class Code : std::uint8_t {
    kSent,
    kQueued,        // peer inbox full: the IAI retries it
    kPrecondition,  // Table 1 preconditions do not hold (incl. no capable receiver): not sent
    kCapacity,      // SKB, term table or conversation table full
    kSendFailed,    // the IAI could not take it
  };
  Code code{Code::kSent};
  std::string_view reason{};  // static text
  [[nodiscard]] bool sent() const noexcept { return code == Code::kSent || code == Code::kQueued; }
};

enum class Decision : std::uint8_t { kAccept, kReject };
struct RequestDecision {
  Decision decision{Decision::kReject};
  std::string_view reason{};
};

enum class EvalOutcome : std::uint8_t {
  kAnswer,   // the writer holds the answering proposition
  kFalse,    // query-if: β does not hold (answered as (not β))
  kUnknown,  // cannot evaluate: answered with failure
};

// What the bridge needs from its agent: the agent's own knowledge and policy,
// and the execution side of the CAS. CasAgent implements it.
class BridgeClient {
 public:
  virtual ~BridgeClient() = default;
  // Agent(i, a) for this agent.
  [[nodiscard]] virtual bool can_do(acl::TermView action) const noexcept = 0;
  [[nodiscard]] virtual bool can_evaluate(acl::TermView beta) const noexcept = 0;
  [[nodiscard]] virtual RequestDecision decide(AgentId from, acl::TermView action) noexcept = 0;
  // Preconditions(a) of Table 1's request row.
  [[nodiscard]] virtual bool preconditions(acl::TermView action) noexcept = 0;
  [[nodiscard]] virtual EvalOutcome evaluate(acl::TermView beta, acl::TermWriter& answer) noexcept = 0;
  // Execution side.
  virtual void intention_adopted(TermRef action) noexcept = 0;
  virtual void intention_dropped(TermRef action) noexcept = 0;
  virtual void desire_achieved(TermRef action, AgentId by) noexcept = 0;
  virtual void desire_failed(TermRef action, AgentId by, std::string_view why) noexcept = 0;
  virtual void desire_dropped(TermRef action) noexcept = 0;
  virtual void belief_added(TermRef proposition) noexcept = 0;
  virtual void query_failed(TermRef beta) noexcept = 0;
};

// A reason copied in: callers pass views into buffers they reuse (a skill
// unit's message, a received ACL message), and the act that reports the
// reason may be sent steps later. Longer text is cut to kReasonChars, ending
// in "...".
class ReasonText {
 public:
  ReasonText() = default;
  explicit ReasonText(std::string_view why) noexcept { assign(why); }
  void assign(std::string_view why) noexcept {
    TextOut out(buf_.data(), buf_.size());
    out.put(why);
    len_ = static_cast<std::uint8_t>(out.size());
    truncated_ = out.truncated();
  }
  void clear() noexcept {
    len_ = 0;
    truncated_ = false;
  }
  [[nodiscard]] std::string_view view() const noexcept { return {buf_.data(), len_}; }
  operator std::string_view() const noexcept { return view(); }  // NOLINT: reads as text
  [[nodiscard]] bool empty() const noexcept { return len_ == 0; }
  [[nodiscard]] bool truncated() const noexcept { return truncated_; }
  friend bool operator==(const ReasonText& a, std::string_view b) noexcept { return a.view() == b; }

 private:
  std::array<char, kReasonChars> buf_{};
  std::uint8_t len_{0};
  bool truncated_{false};
};
static_assert(kReasonChars < 256);

struct BridgeLogEntry {
  std::int64_t time_ms{0};
  acl::Performative performative{acl::Performative::kInform};
  AgentId peer{kNoAgent};
  bool incoming{false};
  ReasonText reason{};  // a copy: the log outlives the message it came from
};

struct BridgeCounters {
  std::array<std::uint32_t, acl::kPerformativeCount> sent{};
  std::array<std::uint32_t, acl::kPerformativeCount> received{};
  std::uint32_t precondition_refused{0};  // explicit or triggered acts not sent
  std::uint32_t not_understood_sent{0};
  std::uint32_t pre_bridge_terms{0};      // inhibit/resume/alert that no filter took (not-understood)
  std::uint32_t functional_replaced{0};   // older beliefs a functional belief replaced
  std::uint32_t stray_replies{0};         // replies matching no conversation
  std::uint32_t skb_errors{0};            // an effect the SKB refused (full/event queue)
  std::uint32_t capacity{0};              // term or conversation table full
  std::uint32_t expired{0};               // reply-by passed
  std::uint32_t send_failures{0};
  std::uint32_t log_overwritten{0};       // bridge log entries lost to newer ones
};

enum class Translation : std::uint8_t {
  kReady,     // params filled
  kNeedInfo,  // `query` holds what to ask the World Modeller
  kInvalid,   // the action cannot be carried out by that kind of unit
};

struct BridgeConfig {
  std::int64_t request_reply_by_ms{2000};  // agree/refuse expected within
  std::int64_t query_reply_by_ms{2000};    // the inform answering a query
  // After agree: inform Done or failure expected within (0: wait forever).
  // Expiry is handled like a missed reply-by: cancel, then failure.
  std::int64_t execution_timeout_ms{0};
};

class SemanticBridge {
 public:
  SemanticBridge(Skb& skb, Iai& iai, BridgeClient& client) noexcept
      : skb_(skb), iai_(iai), client_(client) {}
  void configure(const BridgeConfig& cfg) noexcept { cfg_ = cfg; }

  // ---- The acts of Table 1, preconditions checked, sender effects applied. ----
  ActResult inform(AgentId j, const Formula& phi, std::int64_t now_ms, int conversation = -1) noexcept;
  ActResult request(AgentId j, TermRef a, std::int64_t now_ms) noexcept;
  ActResult agree(AgentId j, TermRef a, std::int64_t now_ms) noexcept;
  ActResult refuse(AgentId j, TermRef a, std::string_view why, std::int64_t now_ms) noexcept;
  ActResult cancel(AgentId j, TermRef a, std::int64_t now_ms) noexcept;
  ActResult failure(AgentId j, TermRef a, std::string_view why, std::int64_t now_ms) noexcept;
  ActResult query(AgentId j, TermRef beta, acl::Performative kind, std::int64_t now_ms) noexcept;

  // Receipt: the receiver's effects, or not-understood.
  void on_message(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  // The triggers.
  void on_event(const Event& e, std::int64_t now_ms) noexcept;

  // Skill-unit parameters for `a` on a unit of `kind`; kNeedInfo writes the
  // query pattern ((pose p1), (label p1)) to ask for into `query`.
  Translation translate(TermRef a, SkillKind kind, SkillParams& out, TermSlot& query) const noexcept;

  // B_i Agent(j, a) lookups (capabilities are stored per action kind, (go-to)).
  [[nodiscard]] bool believes_capable(AgentId j, TermRef a, bool eval) const noexcept;
  [[nodiscard]] AgentId capable_peer(TermRef a, bool eval) const noexcept;
  // Finds the proposition (<head> <place> ...) believed by this agent.
  [[nodiscard]] acl::TermView believed(std::string_view head, acl::TermView place) const noexcept;

  [[nodiscard]] const BridgeCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::size_t log_size() const noexcept { return log_count_; }
  [[nodiscard]] const BridgeLogEntry& log_at(std::size_t i) const noexcept {
    return log_[(log_head_ + i) % kBridgeLog];
  }
  // The newest entry; an empty entry when nothing was logged.
  [[nodiscard]] const BridgeLogEntry& log_latest() const noexcept {
    static constexpr BridgeLogEntry kEmpty{};
    return log_count_ == 0 ? kEmpty : log_at(log_count_ - 1U);
  }

  // The reason the next failure(j, a) reports (e.g. the skill unit's); copied.
  void set_failure_reason(TermRef a, std::string_view why) noexcept {
    if (a < kSkbTerms) fail_reason_[a].assign(why);
  }
  [[nodiscard]] std::string_view failure_reason(TermRef a) const noexcept {
    return a < kSkbTerms ? fail_reason_[a].view() : std::string_view{};
  }

  // B_me p, replacing older beliefs with the same key when p is functional
  // (kFunctionalHeads); true when the SKB holds p. Used for every received
  // inform and CasAgent::believe().
  bool believe(TermRef p) noexcept;

  // SKB change with the error counted; true when the SKB holds the change.
  bool add(const Fact& f) noexcept;
  bool remove(const Fact& f) noexcept;

 private:
  [[nodiscard]] AgentId me() const noexcept { return iai_.me(); }
  ActResult refused(acl::Performative p, AgentId j, std::string_view why, std::int64_t now_ms) noexcept;
  ActResult transmit(acl::AclMessage& msg, TermRef subject, std::int64_t now_ms) noexcept;
  void note(acl::Performative p, AgentId peer, bool incoming, std::string_view why,
            std::int64_t now_ms) noexcept;
  void not_understood(const acl::AclMessage& msg, std::string_view why, std::int64_t now_ms) noexcept;
  // Writes the subject of a reply: the action, or (action "reason").
  bool write_subject(acl::AclMessage& msg, TermRef a, std::string_view why) const noexcept;
  // The action of agree/refuse/cancel/failure content: a, or (a "reason").
  TermRef read_subject(const acl::AclMessage& msg, bool& eval, std::string_view& why) noexcept;

  void receive_inform(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void receive_request(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void receive_agree(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void receive_refuse(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void receive_cancel(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void receive_failure(const acl::AclMessage& msg, std::int64_t now_ms, bool not_understood) noexcept;
  void receive_query(const acl::AclMessage& msg, std::int64_t now_ms) noexcept;
  void answer_query(TermRef beta, std::int64_t now_ms) noexcept;
  void peer_gave_up(AgentId j, TermRef a, bool eval, std::string_view why, std::int64_t now_ms) noexcept;

  void on_asserted(const Fact& f, std::int64_t now_ms) noexcept;
  void on_retracted(const Fact& f, std::int64_t now_ms) noexcept;

  Skb& skb_;
  Iai& iai_;
  BridgeClient& client_;
  BridgeConfig cfg_{};
  BridgeCounters counters_{};
  std::int64_t now_ms_{0};  // of the message or event being handled, for the log
  // Reasons per term slot for acts triggered later by an event, copied in.
  std::array<ReasonText, kSkbTerms> refuse_reason_{};
  std::array<ReasonText, kSkbTerms> fail_reason_{};
  std::array<BridgeLogEntry, kBridgeLog> log_{};
  std::size_t log_head_{0};
  std::size_t log_count_{0};
};

}  // namespace marca::agents::cas
