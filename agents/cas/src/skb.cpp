// Semantic Knowledge Base: bounded fact store and its event queue.
#include "marca/agents/cas/skb.hpp"

namespace marca::agents::cas {

std::string_view to_string(SkbResult r) noexcept {
  switch (r) {
    case SkbResult::kAdded: return "added";
    case SkbResult::kPresent: return "already present";
    case SkbResult::kRemoved: return "removed";
    case SkbResult::kAbsent: return "absent";
    case SkbResult::kFull: return "SKB full";
    case SkbResult::kEventQueueFull: return "SKB event queue full";
    case SkbResult::kBadFact: return "bad fact";
  }
  return "?";
}

namespace {

bool agent_ok(AgentMatch m, AgentId want, AgentId got) noexcept {
  switch (m) {
    case AgentMatch::kExact: return want == got;
    case AgentMatch::kAny: return true;
    case AgentMatch::kAnyBut: return want != got;
  }
  return false;
}

// The belief that contradicts `f`: same fact with the negation right after
// its outer belief layer flipped. Only beliefs contradict; desires do not.
bool complement(const Fact& f, Fact& out) noexcept {
  if (f.depth == 0 || f.prefix[0].op != Modality::kBelief) return false;
  out = f;
  if (f.depth == 1) {
    out.pred_negated = !f.pred_negated;
  } else {
    out.prefix[0].negated = !f.prefix[0].negated;
  }
  return true;
}

}  // namespace

Pattern Pattern::of(const Fact& f) noexcept {
  Pattern p;
  p.depth = f.depth;
  for (std::size_t k = 0; k < kMaxModalDepth; ++k) {
    p.prefix[k] = ModalPattern{f.prefix[k].op, AgentMatch::kExact, f.prefix[k].agent,
                               f.prefix[k].negated};
  }
  p.pred = f.pred;
  p.pred_negated = f.pred_negated;
  p.eval = f.eval;
  p.pred_agent = f.pred_agent;
  p.term = f.term;
  return p;
}

Pattern& Pattern::any_agent(std::size_t layer) noexcept {
  if (layer < kMaxModalDepth) prefix[layer].match = AgentMatch::kAny;
  return *this;
}

Pattern& Pattern::any_agent_but(std::size_t layer, AgentId excluded) noexcept {
  if (layer < kMaxModalDepth) {
    prefix[layer].match = AgentMatch::kAnyBut;
    prefix[layer].agent = excluded;
  }
  return *this;
}

bool Pattern::matches(const Fact& f) const noexcept {
  if (f.depth != depth || f.pred != pred || f.pred_negated != pred_negated || f.eval != eval) {
    return false;
  }
  if (term != kNoTerm && f.term != term) return false;
  if (pred == Predicate::kAgent && !agent_ok(pred_agent_match, pred_agent, f.pred_agent)) {
    return false;
  }
  for (std::size_t k = 0; k < depth && k < kMaxModalDepth; ++k) {
    const ModalPattern& m = prefix[k];
    if (f.prefix[k].op != m.op || f.prefix[k].negated != m.negated ||
        !agent_ok(m.match, m.agent, f.prefix[k].agent)) {
      return false;
    }
  }
  return true;
}

bool Skb::push_event(const Event& e) noexcept {
  if (ev_count_ >= kEventQueue) {
    ++counters_.event_overflow;
    return false;
  }
  events_[(ev_head_ + ev_count_) % kEventQueue] = e;
  ++ev_count_;
  terms_.retain(e.fact.term);
  return true;
}

bool Skb::pop_event(Event& out) noexcept {
  if (ev_count_ == 0) return false;
  out = events_[ev_head_];
  ev_head_ = (ev_head_ + 1) % kEventQueue;
  --ev_count_;
  return true;
}

bool Skb::holds(const Fact& f) const noexcept {
  for (std::size_t k = 0; k < count_; ++k) {
    if (facts_[k] == f) return true;
  }
  return false;
}

int Skb::find(const Pattern& p, std::size_t from) const noexcept {
  for (std::size_t k = from; k < count_; ++k) {
    if (p.matches(facts_[k])) return static_cast<int>(k);
  }
  return -1;
}

std::size_t Skb::count(const Pattern& p) const noexcept {
  std::size_t n = 0;
  for (std::size_t k = 0; k < count_; ++k) n += p.matches(facts_[k]) ? 1U : 0U;
  return n;
}

std::size_t Skb::mentions(TermRef term) const noexcept {
  std::size_t n = 0;
  for (std::size_t k = 0; k < count_; ++k) n += facts_[k].term == term ? 1U : 0U;
  return n;
}

SkbResult Skb::assert_fact(const Fact& f) noexcept {
  if (!terms_.live(f.term) || f.depth > kMaxModalDepth) {
    ++counters_.bad_fact;
    return SkbResult::kBadFact;
  }
  if (holds(f)) return SkbResult::kPresent;
  Fact contra;
  const bool has_contra = complement(f, contra) && holds(contra);
  const std::size_t events_needed = has_contra ? 2U : 1U;
  if (event_room() < events_needed) {
    ++counters_.event_overflow;
    return SkbResult::kEventQueueFull;
  }
  if (has_contra) (void)retract(contra);
  if (count_ >= kCapacity) {
    ++counters_.full;
    return SkbResult::kFull;
  }
  facts_[count_++] = f;
  terms_.retain(f.term);
  ++counters_.asserted;
  journal_.record(true, f, terms_);
  (void)push_event(Event{EventKind::kAsserted, f, kNoAgent, acl::Performative::kInform});
  return SkbResult::kAdded;
}

SkbResult Skb::remove_at(std::size_t index) noexcept {
  if (event_room() == 0) {
    ++counters_.event_overflow;
    return SkbResult::kEventQueueFull;
  }
  const Fact f = facts_[index];
  // Order is not part of the SKB's meaning; swap-remove keeps this O(1).
  facts_[index] = facts_[count_ - 1U];
  --count_;
  ++counters_.retracted;
  journal_.record(false, f, terms_);
  (void)push_event(Event{EventKind::kRetracted, f, kNoAgent, acl::Performative::kInform});
  terms_.release(f.term);  // the event still retains it
  return SkbResult::kRemoved;
}

SkbResult Skb::retract(const Fact& f) noexcept {
  for (std::size_t k = 0; k < count_; ++k) {
    if (facts_[k] == f) return remove_at(k);
  }
  return SkbResult::kAbsent;
}

std::size_t Skb::retract_matching(const Pattern& p) noexcept {
  std::size_t removed = 0;
  std::size_t k = 0;
  // Each pass either removes (count_ shrinks) or advances: at most 2*capacity steps.
  for (std::size_t guard = 0; guard < 2 * kCapacity && k < count_; ++guard) {
    if (!p.matches(facts_[k])) {
      ++k;
      continue;
    }
    if (remove_at(k) != SkbResult::kRemoved) break;
    ++removed;
  }
  return removed;
}

std::size_t Skb::forget(TermRef term) noexcept {
  std::size_t removed = 0;
  std::size_t k = 0;
  for (std::size_t guard = 0; guard < 2 * kCapacity && k < count_; ++guard) {
    if (facts_[k].term != term) {
      ++k;
      continue;
    }
    if (remove_at(k) != SkbResult::kRemoved) break;
    ++removed;
  }
  return removed;
}

// ---- journal ----

void SkbJournal::record(bool added, const Fact& f, const TermTable& terms) noexcept {
  std::size_t slot = 0;
  if (count_ == kSkbJournal) {
    slot = head_;
    head_ = (head_ + 1U) % kSkbJournal;
    ++overwritten_;
  } else {
    slot = (head_ + count_) % kSkbJournal;
    ++count_;
  }
  JournalEntry& e = ring_[slot];
  e.seq = next_seq_++;
  e.added = added;
  e.fact = f;
  TextOut out(e.text.data(), e.text.size());
  format_term(terms.view(f.term), out);
  e.text_len = static_cast<std::uint8_t>(out.size());
  e.text_truncated = out.truncated();
}

const JournalEntry* SkbJournal::find(std::uint64_t seq) const noexcept {
  if (seq < first_seq() || seq > last_seq()) return nullptr;
  const auto offset = static_cast<std::size_t>(seq - first_seq());
  return &ring_[(head_ + offset) % kSkbJournal];
}

namespace {

void put_name(TextOut& out, AgentId who, const acl::AgentDirectory* dir) noexcept {
  const std::string_view n = dir != nullptr ? dir->name(who) : std::string_view{};
  if (!n.empty()) {
    out.put(n);
    return;
  }
  std::array<char, 3> d{};
  std::size_t len = 0;
  unsigned v = who;
  do {
    d[2U - len] = static_cast<char>('0' + v % 10U);
    v /= 10U;
    ++len;
  } while (v != 0 && len < d.size());
  out.put(std::string_view(d.data() + d.size() - len, len));
}

char letter(Modality m) noexcept {
  switch (m) {
    case Modality::kBelief: return 'B';
    case Modality::kDesire: return 'D';
    case Modality::kIntention: return 'I';
  }
  return '?';
}

}  // namespace

std::size_t format_journal_entry(const JournalEntry& e, char* buf, std::size_t cap,
                                 const acl::AgentDirectory* dir) noexcept {
  TextOut out(buf, cap);
  const Fact& f = e.fact;
  const AgentId owner = f.depth > 0 ? f.prefix[0].agent : kNoAgent;
  out.put(e.added ? '+' : '-');
  for (std::size_t k = 0; k < f.depth && k < kMaxModalDepth; ++k) {
    if (k > 0) out.put(' ');
    out.put(letter(f.prefix[k].op));
    if (f.prefix[k].agent != owner) {
      out.put('_');
      put_name(out, f.prefix[k].agent, dir);
    }
    if (f.prefix[k].negated) out.put(" not");
  }
  out.put(' ');
  if (f.pred_negated) out.put("not ");
  const std::string_view term = e.term_text();
  auto put_term = [&]() { out.put(term); };
  switch (f.pred) {
    case Predicate::kHolds:
      if (f.eval) {
        out.put("Eval(");
        put_term();
        out.put(')');
      } else {
        put_term();
      }
      break;
    case Predicate::kDone:
    case Predicate::kFeasible:
      out.put(f.pred == Predicate::kDone ? "Done(" : "Feasible(");
      if (f.eval) out.put("Eval(");
      put_term();
      if (f.eval) out.put(')');
      out.put(')');
      break;
    case Predicate::kAgent:
      out.put("Agent(");
      if (f.pred_agent == owner) {
        out.put("self");
      } else {
        put_name(out, f.pred_agent, dir);
      }
      out.put(", ");
      if (f.eval) out.put("Eval(");
      put_term();
      if (f.eval) out.put(')');
      out.put(')');
      break;
  }
  return out.size();
}

}  // namespace marca::agents::cas
