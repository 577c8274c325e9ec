// Semantic Knowledge Base: the agent's mental state as a bounded set of facts
// plus the queue of update events that drives the agent (the paper's
// event-driven execution model: every + and - is an event that may trigger a
// communicative act or a skill unit). Nothing here allocates; a full table or
// queue is a result, counted, and leaves the SKB unchanged.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marca/acl/agent_directory.hpp"
#include "marca/acl/performative.hpp"
#include "marca/agents/cas/fact.hpp"

namespace marca::agents::cas {

enum class [[nodiscard]] SkbResult : std::uint8_t {
  kAdded,
  kPresent,         // idempotent insert: already there, no event
  kRemoved,
  kAbsent,          // retract of a fact that is not there, no event
  kFull,            // kSkbFacts reached
  kEventQueueFull,  // the update would have no event; refused
  kBadFact,         // term not live, or prefix too deep
};

[[nodiscard]] std::string_view to_string(SkbResult r) noexcept;

enum class EventKind : std::uint8_t {
  kAsserted,             // fact added
  kRetracted,            // fact removed
  kConversationExpired,  // reply-by passed; fact = the awaited act's subject
  kSendFailed,           // a peer inbox stayed full through every retry
};

struct Event {
  EventKind kind{EventKind::kAsserted};
  Fact fact{};
  AgentId peer{kNoAgent};
  acl::Performative performative{acl::Performative::kInform};
};

enum class AgentMatch : std::uint8_t { kExact, kAny, kAnyBut };

struct ModalPattern {
  Modality op{Modality::kBelief};
  AgentMatch match{AgentMatch::kExact};
  AgentId agent{kNoAgent};
  bool negated{false};
};

// A fact with holes: any agent (or any agent but one) per layer, any term.
struct Pattern {
  std::array<ModalPattern, kMaxModalDepth> prefix{};
  std::uint8_t depth{0};
  Predicate pred{Predicate::kHolds};
  bool pred_negated{false};
  bool eval{false};
  AgentMatch pred_agent_match{AgentMatch::kExact};
  AgentId pred_agent{kNoAgent};
  TermRef term{kNoTerm};  // kNoTerm: any term

  // The exact pattern of `f`; then open holes with the helpers.
  [[nodiscard]] static Pattern of(const Fact& f) noexcept;
  Pattern& any_agent(std::size_t layer) noexcept;
  Pattern& any_agent_but(std::size_t layer, AgentId excluded) noexcept;
  Pattern& any_term() noexcept {
    term = kNoTerm;
    return *this;
  }
  Pattern& any_capable_agent() noexcept {
    pred_agent_match = AgentMatch::kAny;
    return *this;
  }
  [[nodiscard]] bool matches(const Fact& f) const noexcept;
};

struct SkbCounters {
  std::uint32_t asserted{0};
  std::uint32_t retracted{0};
  std::uint32_t full{0};
  std::uint32_t event_overflow{0};
  std::uint32_t bad_fact{0};
};

// One SKB change as the host's log sees it. The term text is a snapshot taken
// when the change was made: by the time the host reads the journal the term
// may have been forgotten and its slot reused, so `fact.term` alone would lie.
struct JournalEntry {
  std::uint64_t seq{0};    // 1, 2, 3, ... per SKB; 0: empty
  bool added{true};        // + (assert) or - (retract)
  Fact fact{};             // modal nesting, predicate, term ref at the time
  std::uint8_t text_len{0};
  bool text_truncated{false};  // the term was longer than kJournalTermChars
  std::array<char, kJournalTermChars> text{};
  [[nodiscard]] std::string_view term_text() const noexcept { return {text.data(), text_len}; }
};

// Ring of the last kSkbJournal changes, overwriting the oldest (counted). The
// host reads it between steps by sequence number:
//   for (auto s = last + 1; s <= j.last_seq(); ++s) if (auto* e = j.find(s)) ...
// Not for a concurrent reader: the sim reads it in lockstep after the cycle.
class SkbJournal {
 public:
  void record(bool added, const Fact& f, const TermTable& terms) noexcept;
  // The newest sequence number (0: nothing recorded yet).
  [[nodiscard]] std::uint64_t last_seq() const noexcept { return next_seq_ - 1U; }
  // The oldest sequence number still held (last_seq() + 1 when empty).
  [[nodiscard]] std::uint64_t first_seq() const noexcept { return next_seq_ - count_; }
  // The entry `seq`, or nullptr when it was overwritten or not yet made.
  [[nodiscard]] const JournalEntry* find(std::uint64_t seq) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return kSkbJournal; }
  [[nodiscard]] std::uint64_t overwritten() const noexcept { return overwritten_; }

 private:
  std::array<JournalEntry, kSkbJournal> ring_{};
  std::size_t head_{0};  // index of the oldest entry
  std::size_t count_{0};
  std::uint64_t next_seq_{1};
  std::uint64_t overwritten_{0};
};

// One entry as an acl.log note, e.g. `+I Done((go-to p1))`,
// `-D Done((plan (go-to "Ana's office")))`, `+B B_agenda D Done((open-door "door-3"))`,
// `+B not Feasible((go-to p1))`, `+B (pose p1 0.2 12.3 0.21)`.
// Layers about the SKB's owner (the outer layer's agent) print without an
// agent; others print _name with `dir`, _<id> without. "not" is the negation
// after a layer (B_j not I_i ...). Writes at most `cap` bytes (no NUL) and
// returns the length; a line cut short ends in "...".
std::size_t format_journal_entry(const JournalEntry& e, char* buf, std::size_t cap,
                                 const acl::AgentDirectory* dir = nullptr) noexcept;

class Skb {
 public:
  static constexpr std::size_t kCapacity = kSkbFacts;

  [[nodiscard]] TermTable& terms() noexcept { return terms_; }
  [[nodiscard]] const TermTable& terms() const noexcept { return terms_; }

  // (+) Idempotent. Asserting a belief B_x ¬p retracts B_x p (and vice versa):
  // an agent does not hold both.
  SkbResult assert_fact(const Fact& f) noexcept;
  // (-)
  SkbResult retract(const Fact& f) noexcept;
  // Retracts every fact matching `p`; returns how many; stops (and counts)
  // when the event queue fills.
  std::size_t retract_matching(const Pattern& p) noexcept;
  // Forgets every fact whose argument is `term`.
  std::size_t forget(TermRef term) noexcept;

  [[nodiscard]] bool holds(const Fact& f) const noexcept;
  [[nodiscard]] bool any(const Pattern& p) const noexcept { return find(p) >= 0; }
  // Index of the first matching fact at or after `from`, or -1.
  [[nodiscard]] int find(const Pattern& p, std::size_t from = 0) const noexcept;
  [[nodiscard]] std::size_t count(const Pattern& p) const noexcept;
  [[nodiscard]] const Fact& at(std::size_t index) const noexcept { return facts_[index]; }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return kCapacity; }
  // The number of facts (of any kind) that mention `term`.
  [[nodiscard]] std::size_t mentions(TermRef term) const noexcept;

  // Events, oldest first. The event holds its term until event_done().
  [[nodiscard]] bool pop_event(Event& out) noexcept;
  void event_done(const Event& e) noexcept { terms_.release(e.fact.term); }
  // For the IAI and bridge: non-SKB events share the queue so ordering holds.
  [[nodiscard]] bool push_event(const Event& e) noexcept;
  [[nodiscard]] std::size_t pending_events() const noexcept { return ev_count_; }
  [[nodiscard]] std::size_t event_room() const noexcept { return kEventQueue - ev_count_; }

  [[nodiscard]] const SkbCounters& counters() const noexcept { return counters_; }
  // Every + and - made to this SKB, for the host's log.
  [[nodiscard]] const SkbJournal& journal() const noexcept { return journal_; }

 private:
  SkbResult remove_at(std::size_t index) noexcept;

  std::array<Fact, kCapacity> facts_{};
  std::size_t count_{0};
  std::array<Event, kEventQueue> events_{};
  std::size_t ev_head_{0};
  std::size_t ev_count_{0};
  TermTable terms_{};
  SkbCounters counters_{};
  SkbJournal journal_{};
};

}  // namespace marca::agents::cas
