// The fact of a Semantic Knowledge Base: a bounded modal prefix (B_i, D_i, I_i,
// each possibly negated) over one predicate (a plain proposition, Done,
// Feasible or Agent) whose argument is a term interned in the SKB's TermTable.
// Facts are small values compared field by field; terms are compared once,
// structurally, when interned, so equal actions share one TermRef.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "marca/acl/agent_directory.hpp"
#include "marca/acl/term.hpp"
#include "marca/agents/cas/capacity.hpp"

namespace marca::agents::cas {

using acl::AgentId;
using acl::kNoAgent;

enum class Modality : std::uint8_t { kBelief, kDesire, kIntention };

// One layer of the prefix; `negated` is the negation right after the layer
// (B_i ¬I_j ...: the I_j layer is negated).
struct Modal {
  Modality op{Modality::kBelief};
  AgentId agent{kNoAgent};
  bool negated{false};
  friend bool operator==(const Modal&, const Modal&) = default;
};

enum class Predicate : std::uint8_t {
  kHolds,     // the term itself is a proposition: (pose "p1" 0.2 12.3 0.0)
  kDone,      // Done(a)
  kFeasible,  // Feasible(a)
  kAgent,     // Agent(agent, a); `a` names an action kind, e.g. (go-to)
};

using TermRef = std::uint8_t;
inline constexpr TermRef kNoTerm = 0xFF;
static_assert(kSkbTerms < kNoTerm);

struct Fact {
  std::array<Modal, kMaxModalDepth> prefix{};
  std::uint8_t depth{0};
  Predicate pred{Predicate::kHolds};
  bool pred_negated{false};     // ¬Feasible(a)
  bool eval{false};             // the argument is Eval(term): Done(Eval(β)), Agent(j, Eval(β))
  AgentId pred_agent{kNoAgent}; // the i of Agent(i, a)
  TermRef term{kNoTerm};

  friend bool operator==(const Fact& a, const Fact& b) noexcept {
    if (a.depth != b.depth || a.pred != b.pred || a.pred_negated != b.pred_negated ||
        a.eval != b.eval || a.pred_agent != b.pred_agent || a.term != b.term) {
      return false;
    }
    for (std::size_t k = 0; k < a.depth && k < kMaxModalDepth; ++k) {
      if (!(a.prefix[k] == b.prefix[k])) return false;
    }
    return true;
  }
};

static_assert(std::is_trivially_copyable_v<Fact>, "facts are copied into events and queues");

// Fluent builder so that Table 1 reads as written: B(i).B(j).D(i).done(a).
class FactBuilder {
 public:
  FactBuilder& B(AgentId who) noexcept { return push(Modality::kBelief, who); }
  FactBuilder& D(AgentId who) noexcept { return push(Modality::kDesire, who); }
  FactBuilder& I(AgentId who) noexcept { return push(Modality::kIntention, who); }
  // ¬ in front of the next layer or predicate.
  FactBuilder& Not() noexcept { pending_not_ = true; return *this; }

  [[nodiscard]] Fact done(TermRef a) noexcept { return finish(Predicate::kDone, a); }
  [[nodiscard]] Fact done_eval(TermRef beta) noexcept { return finish(Predicate::kDone, beta, true); }
  [[nodiscard]] Fact feasible(TermRef a) noexcept { return finish(Predicate::kFeasible, a); }
  [[nodiscard]] Fact holds(TermRef p) noexcept { return finish(Predicate::kHolds, p); }
  [[nodiscard]] Fact eval(TermRef beta) noexcept { return finish(Predicate::kHolds, beta, true); }
  [[nodiscard]] Fact agent(AgentId who, TermRef kind, bool eval_kind = false) noexcept {
    f_.pred_agent = who;
    return finish(Predicate::kAgent, kind, eval_kind);
  }
  // True when more than kMaxModalDepth layers were pushed (the fact is unusable).
  [[nodiscard]] bool overflowed() const noexcept { return overflow_; }

 private:
  FactBuilder& push(Modality op, AgentId who) noexcept {
    if (pending_not_ && f_.depth > 0) f_.prefix[f_.depth - 1U].negated = true;
    pending_not_ = false;
    if (f_.depth >= kMaxModalDepth) {
      overflow_ = true;
      return *this;
    }
    f_.prefix[f_.depth] = Modal{op, who, false};
    ++f_.depth;
    return *this;
  }
  Fact finish(Predicate p, TermRef t, bool eval = false) noexcept {
    if (pending_not_) f_.pred_negated = true;
    f_.pred = p;
    f_.term = t;
    f_.eval = eval;
    return f_;
  }
  Fact f_{};
  bool pending_not_{false};
  bool overflow_{false};
};

[[nodiscard]] inline FactBuilder B(AgentId who) noexcept { return FactBuilder{}.B(who); }
[[nodiscard]] inline FactBuilder D(AgentId who) noexcept { return FactBuilder{}.D(who); }
[[nodiscard]] inline FactBuilder I(AgentId who) noexcept { return FactBuilder{}.I(who); }

// Not() is stored on the layer before it: B(i).Not().I(j) sets prefix[0].negated,
// B(i).Not().feasible(a) sets pred_negated. Table 1 never stores a negation in
// front of the outermost layer (¬B_i ... appears only as a precondition, i.e.
// the absence of a fact), so there is no flag for it.

using TermSlot = acl::TermBuffer<kTermNodes, kTermArenaBytes>;

enum class [[nodiscard]] TermStatusCode : std::uint8_t { kOk, kTableFull, kTooLarge, kInvalid };

// Interned terms. A slot is live while facts, events or holders retain it;
// freshly interned slots live until the next collect() (end of the agent step),
// so a step may intern, then assert.
class TermTable {
 public:
  // The ref of a term equal to `view` (copied in if new), or kNoTerm with `status`.
  TermRef intern(acl::TermView view, TermStatusCode* status = nullptr) noexcept;
  // Builds a one-symbol list (go-to) used for capabilities.
  TermRef intern_kind(std::string_view head, TermStatusCode* status = nullptr) noexcept;
  // Existing ref of an equal term, or kNoTerm (no allocation).
  [[nodiscard]] TermRef find(acl::TermView view) const noexcept;
  [[nodiscard]] TermRef find_copy(const TermSlot& probe) const noexcept;
  void retain(TermRef r) noexcept;
  void release(TermRef r) noexcept;
  // Frees slots nobody retains.
  void collect() noexcept;

  [[nodiscard]] acl::TermView view(TermRef r) const noexcept;
  [[nodiscard]] bool live(TermRef r) const noexcept { return r < kSkbTerms && slots_[r].live; }
  [[nodiscard]] std::uint16_t refs(TermRef r) const noexcept { return r < kSkbTerms ? slots_[r].refs : 0; }
  [[nodiscard]] std::size_t live_count() const noexcept;
  [[nodiscard]] std::uint32_t full_count() const noexcept { return full_; }

 private:
  struct Slot {
    TermSlot term;
    std::uint16_t refs{0};
    bool live{false};
  };
  std::array<Slot, kSkbTerms> slots_{};
  std::uint32_t full_{0};
};

// Copies the subtree at `src` into `w` (bounded by the depth of terms).
[[nodiscard]] acl::TermStatus copy_term(acl::TermView src, acl::TermWriter& w) noexcept;

// Bounded text output for log lines: never writes past `cap`; once full it
// keeps the last bytes for the marker "..." so that a cut line says so.
class TextOut {
 public:
  TextOut(char* buf, std::size_t cap) noexcept : buf_(buf), cap_(cap) {}
  void put(std::string_view s) noexcept;
  void put(char c) noexcept { put(std::string_view(&c, 1)); }
  [[nodiscard]] std::size_t size() const noexcept { return len_; }
  [[nodiscard]] bool truncated() const noexcept { return truncated_; }
  [[nodiscard]] std::string_view view() const noexcept { return {buf_, len_}; }

 private:
  char* buf_;
  std::size_t cap_;
  std::size_t len_{0};
  bool truncated_{false};
};

// A term as SL text: symbols bare, strings quoted (\" and \\ escaped),
// shortest round-trip numbers, lists in parentheses: (go-to "Ana's office").
// Allocation-free; recursion is bounded by acl::kMaxTermDepth.
void format_term(acl::TermView t, TextOut& out) noexcept;

}  // namespace marca::agents::cas
