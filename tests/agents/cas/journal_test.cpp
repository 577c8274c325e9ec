// SKB change journal: every + and - is recorded with a sequence number, the
// term text survives the term being forgotten, the ring overwrites the oldest
// (counted), and the acl.log formatter never writes past its buffer.
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"
#include "marca/agents/cas/skb.hpp"

namespace marca::agents::cas::test {
namespace {

constexpr AgentId kMe = 1;
constexpr AgentId kPeer = 2;

std::string line(const JournalEntry& e, const acl::AgentDirectory* dir = nullptr) {
  std::array<char, 256> buf{};
  const std::size_t n = format_journal_entry(e, buf.data(), buf.size(), dir);
  return std::string(buf.data(), n);
}

void drain(Skb& skb) {
  Event e;
  while (skb.pop_event(e)) skb.event_done(e);
}

TermSlot plan_go_to(std::string_view place) {
  return term([&](acl::TermWriter& w) {
    (void)w.open();
    (void)w.symbol("plan");
    (void)write_go_to(w, place);
    (void)w.close();
    return w.finish();
  });
}

TEST(SkbJournal, EveryChangeIsAnEntryWithItsSequenceNumber) {
  Skb skb;
  EXPECT_EQ(skb.journal().last_seq(), 0U);
  EXPECT_EQ(skb.journal().first_seq(), 1U);
  EXPECT_EQ(skb.journal().find(1), nullptr);
  const TermRef a = skb.terms().intern(go_to("p1", true).root());
  const TermRef plan = skb.terms().intern(plan_go_to("Ana's office").root());
  ASSERT_EQ(skb.assert_fact(I(kMe).done(a)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(D(kMe).done(plan)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(I(kMe).done(a)), SkbResult::kPresent);  // no change, no entry
  ASSERT_EQ(skb.retract(D(kMe).done(plan)), SkbResult::kRemoved);
  ASSERT_EQ(skb.assert_fact(B(kMe).done(a)), SkbResult::kAdded);
  const SkbJournal& j = skb.journal();
  ASSERT_EQ(j.last_seq(), 4U);
  ASSERT_EQ(j.size(), 4U);
  EXPECT_EQ(line(*j.find(1)), "+I Done((go-to p1))");
  EXPECT_EQ(line(*j.find(2)), "+D Done((plan (go-to \"Ana's office\")))");
  EXPECT_EQ(line(*j.find(3)), "-D Done((plan (go-to \"Ana's office\")))");
  EXPECT_EQ(line(*j.find(4)), "+B Done((go-to p1))");
  EXPECT_TRUE(j.find(1)->added);
  EXPECT_FALSE(j.find(3)->added);
  EXPECT_EQ(j.find(3)->fact, D(kMe).done(plan));
  EXPECT_EQ(j.find(5), nullptr);
}

TEST(SkbJournal, NestingNegationAgentsAndPredicatesAreSpelledOut) {
  Skb skb;
  const TermRef a = skb.terms().intern(open_door("door-3").root());
  const TermRef p = skb.terms().intern(pose("p1", 0.2, 12.3, 0.21, true).root());
  const TermRef k = skb.terms().intern_kind("go-to");
  ASSERT_EQ(skb.assert_fact(B(kMe).B(kPeer).D(kMe).done(a)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(D(kMe).B(kPeer).Not().I(kMe).done(a)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(B(kMe).Not().feasible(a)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(B(kMe).holds(p)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(B(kMe).agent(kPeer, k)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(D(kMe).done_eval(p)), SkbResult::kAdded);
  const SkbJournal& j = skb.journal();
  EXPECT_EQ(line(*j.find(1)), "+B B_2 D Done((open-door \"door-3\"))");
  EXPECT_EQ(line(*j.find(2)), "+D B_2 not I Done((open-door \"door-3\"))");
  EXPECT_EQ(line(*j.find(3)), "+B not Feasible((open-door \"door-3\"))");
  EXPECT_EQ(line(*j.find(4)), "+B (pose p1 0.2 12.3 0.21)");
  EXPECT_EQ(line(*j.find(5)), "+B Agent(2, (go-to))");
  EXPECT_EQ(line(*j.find(6)), "+D Done(Eval((pose p1 0.2 12.3 0.21)))");
  // With the bus's directory the agents have their names.
  acl::AgentDirectory dir;
  ASSERT_TRUE(dir.intern("none").has_value());
  ASSERT_EQ(dir.intern("agenda"), std::optional<AgentId>(kMe));
  ASSERT_EQ(dir.intern("manip"), std::optional<AgentId>(kPeer));
  EXPECT_EQ(line(*j.find(1), &dir), "+B B_manip D Done((open-door \"door-3\"))");
  EXPECT_EQ(line(*j.find(5), &dir), "+B Agent(manip, (go-to))");
}

TEST(SkbJournal, BeliefRevisionIsTwoEntriesInOrder) {
  Skb skb;
  const TermRef a = skb.terms().intern(go_to("p1", true).root());
  ASSERT_EQ(skb.assert_fact(B(kMe).I(kPeer).done(a)), SkbResult::kAdded);
  ASSERT_EQ(skb.assert_fact(B(kMe).Not().I(kPeer).done(a)), SkbResult::kAdded);
  const SkbJournal& j = skb.journal();
  ASSERT_EQ(j.last_seq(), 3U);
  EXPECT_EQ(line(*j.find(2)), "-B I_2 Done((go-to p1))");
  EXPECT_EQ(line(*j.find(3)), "+B not I_2 Done((go-to p1))");
}

TEST(SkbJournal, TermTextSurvivesForgettingAndSlotReuse) {
  Skb skb;
  const TermRef a = skb.terms().intern(go_to("p1", true).root());
  ASSERT_EQ(skb.assert_fact(I(kMe).done(a)), SkbResult::kAdded);
  EXPECT_EQ(skb.forget(a), 1U);
  drain(skb);
  skb.terms().collect();
  ASSERT_FALSE(skb.terms().live(a));
  // The freed slot now holds another term.
  const TermRef b = skb.terms().intern(open_door("door-9").root());
  EXPECT_EQ(b, a);
  ASSERT_EQ(skb.assert_fact(I(kMe).done(b)), SkbResult::kAdded);
  EXPECT_EQ(line(*skb.journal().find(1)), "+I Done((go-to p1))");
  EXPECT_EQ(line(*skb.journal().find(2)), "-I Done((go-to p1))");
  EXPECT_EQ(line(*skb.journal().find(3)), "+I Done((open-door \"door-9\"))");
}

TEST(SkbJournal, RingOverwritesTheOldestAndCountsIt) {
  Skb skb;
  const TermRef k = skb.terms().intern_kind("stop");
  const std::size_t n = SkbJournal::capacity() + 5U;
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(skb.assert_fact(B(kMe).agent(static_cast<AgentId>(i), k)), SkbResult::kAdded);
    drain(skb);
  }
  const SkbJournal& j = skb.journal();
  EXPECT_EQ(j.size(), SkbJournal::capacity());
  EXPECT_EQ(j.last_seq(), n);
  EXPECT_EQ(j.first_seq(), 6U);
  EXPECT_EQ(j.overwritten(), 5U);
  EXPECT_EQ(j.find(5), nullptr);
  ASSERT_NE(j.find(6), nullptr);
  EXPECT_EQ(j.find(6)->seq, 6U);
  EXPECT_EQ(j.find(6)->fact.pred_agent, 5U);
  // A reader that kept up sees every sequence number exactly once.
  std::uint64_t seen = 0;
  for (std::uint64_t s = j.first_seq(); s <= j.last_seq(); ++s) {
    ASSERT_NE(j.find(s), nullptr);
    EXPECT_EQ(j.find(s)->seq, s);
    ++seen;
  }
  EXPECT_EQ(seen, SkbJournal::capacity());
}

TEST(SkbJournal, LongTermsAndSmallBuffersAreCutWithAMarkerNeverOverflowed) {
  Skb skb;
  const TermSlot long_plan = term([](acl::TermWriter& w) {
    (void)w.open();
    (void)w.symbol("execute-plan");
    for (int i = 0; i < 6; ++i) (void)write_go_to(w, "a rather long place name");
    (void)w.close();
    return w.finish();
  });
  const TermRef a = skb.terms().intern(long_plan.root());
  ASSERT_NE(a, kNoTerm);
  ASSERT_EQ(skb.assert_fact(I(kMe).done(a)), SkbResult::kAdded);
  const JournalEntry& e = *skb.journal().find(1);
  EXPECT_TRUE(e.text_truncated);
  EXPECT_EQ(e.term_text().size(), kJournalTermChars);
  EXPECT_EQ(e.term_text().substr(e.term_text().size() - 3U), "...");
  EXPECT_EQ(e.term_text().substr(0, 22), "(execute-plan (go-to \"");
  // A small output buffer: exactly `cap` bytes, ending in the marker; the
  // guard bytes after it are untouched.
  std::array<char, 24> buf{};
  buf.fill('#');
  const std::size_t n = format_journal_entry(e, buf.data(), 16);
  EXPECT_EQ(n, 16U);
  EXPECT_EQ(std::string(buf.data(), n), "+I Done((exec...");
  for (std::size_t i = 16; i < buf.size(); ++i) EXPECT_EQ(buf[i], '#');
  EXPECT_EQ(format_journal_entry(e, buf.data(), 0), 0U);
}

TEST(SkbJournal, StringsAreEscaped) {
  Skb skb;
  const TermRef a = skb.terms().intern(go_to("say \"hi\" \\ bye").root());
  ASSERT_EQ(skb.assert_fact(I(kMe).done(a)), SkbResult::kAdded);
  EXPECT_EQ(line(*skb.journal().find(1)), "+I Done((go-to \"say \\\"hi\\\" \\\\ bye\"))");
}

// In a running agent the journal tells what each step changed.
TEST(SkbJournal, AgentStepsAreObservable) {
  World w;
  TestAgent& a = w.add("agenda");
  TestAgent& b = w.add("manip");
  FakeUnit arm{"arm", SkillKind::kRobotic, {ActionKind::kOpenDoor}};
  ASSERT_TRUE(b.add_skill_unit(arm));
  ASSERT_TRUE(b.add_capability("open-door"));
  ASSERT_TRUE(a.believe_capable(b.id(), "open-door"));
  const std::uint64_t before = b.skb().journal().last_seq();
  ASSERT_NE(a.desire(open_door("door-3").root()), kNoTerm);
  w.run(3);
  std::vector<std::string> lines;
  const SkbJournal& j = b.skb().journal();
  for (std::uint64_t s = before + 1; s <= j.last_seq(); ++s) {
    lines.push_back(line(*j.find(s), &w.bus().directory()));
  }
  ASSERT_GE(lines.size(), 3U);
  EXPECT_EQ(lines[0], "+B D_agenda Done((open-door \"door-3\"))");
  EXPECT_EQ(lines[1], "+I Done((open-door \"door-3\"))");
  EXPECT_EQ(lines[2], "+B B_agenda I Done((open-door \"door-3\"))");
}

}  // namespace
}  // namespace marca::agents::cas::test
