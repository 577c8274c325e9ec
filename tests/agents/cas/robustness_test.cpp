// Property test: a storm of random messages (random performatives, threading
// fields and content mixing ontology terms with garbage) never breaks an
// agent's invariants, and the agent still serves a clean request afterwards.
// Also: the task-table entry point step_task().
#include <gtest/gtest.h>

#include <iterator>
#include <random>

#include "harness.hpp"
#include "marca/rt/supervision.hpp"
#include "marca/rt/task.hpp"

namespace marca::agents::cas::test {
namespace {

using acl::Performative;

// A random term: mostly ontology-shaped, sometimes garbage.
void random_term(std::mt19937& rng, acl::TermWriter& w, int depth) {
  static constexpr std::string_view kHeads[] = {"go-to", "open-door", "stop", "plan", "execute-plan",
                                                "pose", "label", "door-state", "energy", "done",
                                                "not", "eval", "feasible", "fly-to", "at",
                                                "parent", "inhibit", "resume", "alert",
                                                "alert-cleared", "dock"};
  static constexpr std::string_view kNames[] = {"p1", "door-3", "robot", "open", "closed",
                                                ":for", ":max-s", "obstacle-stop"};
  std::uniform_int_distribution<int> pick(0, 9);
  const int k = pick(rng);
  if (depth > 3 || k < 3) {
    switch (k % 4) {
      case 0: (void)w.string(kNames[rng() % std::size(kNames)]); break;
      case 1: (void)w.symbol(kNames[rng() % std::size(kNames)]); break;
      case 2: (void)w.real(static_cast<double>(rng() % 100) / 10.0); break;
      default: (void)w.integer(static_cast<std::int64_t>(rng() % 7)); break;
    }
    return;
  }
  (void)w.open();
  (void)w.symbol(kHeads[rng() % std::size(kHeads)]);
  const int n = static_cast<int>(rng() % 4);
  for (int i = 0; i < n; ++i) random_term(rng, w, depth + 1);
  (void)w.close();
}

TEST(Robustness, RandomMessagesKeepInvariants) {
  World w;
  TestAgent& peer = w.add("peer");
  TestAgent& a = w.add("victim");
  FakeUnit arm{"arm", SkillKind::kRobotic, {ActionKind::kOpenDoor, ActionKind::kStop}};
  ASSERT_TRUE(a.add_skill_unit(arm));
  ASSERT_TRUE(a.add_capability("open-door"));
  ASSERT_TRUE(a.add_capability("stop"));
  ASSERT_TRUE(a.add_evaluation("pose"));
  w.bus().seal();
  std::mt19937 rng(20261213);
  constexpr Performative kPerfs[] = {Performative::kInform, Performative::kRequest, Performative::kAgree,
                                     Performative::kRefuse, Performative::kCancel, Performative::kFailure,
                                     Performative::kQueryRef, Performative::kQueryIf,
                                     Performative::kNotUnderstood, Performative::kPropose};
  for (int round = 0; round < 400; ++round) {
    acl::AclMessage m;
    m.performative = kPerfs[rng() % 10];
    m.sender = peer.id();
    (void)m.receivers.add(a.id());
    if (rng() % 2) (void)m.in_reply_to.assign("r1-" + std::to_string(rng() % 4));
    (void)m.reply_with.assign("x" + std::to_string(round));
    acl::TermWriter tw(m.content);
    const std::string door = "door-" + std::to_string(rng() % 3);
    switch (rng() % 8) {
      case 0: (void)write_open_door(tw, door); break;
      case 1: (void)write_stop(tw); break;
      case 2:
        (void)tw.open();
        (void)tw.symbol("done");
        (void)write_open_door(tw, door);
        (void)tw.close();
        break;
      case 3: (void)write_door_state(tw, door, rng() % 2 ? "open" : "closed"); break;
      default: random_term(rng, tw, 0); break;
    }
    if (tw.finish() != acl::TermStatus::kOk) m.content.clear();
    (void)w.bus().send(m);
    if (rng() % 3 == 0) arm.outcome = static_cast<SkillStatus>(rng() % 3);
    a.step(w.now());
    w.advance(10);
    acl::AclMessage drop;
    while (w.bus().receive(peer.id(), drop)) {
    }
    // Invariants: bounded tables; every fact names a live term.
    ASSERT_LE(a.skb().size(), Skb::kCapacity);
    ASSERT_LE(a.iai().open_count(), kConversations);
    for (std::size_t k = 0; k < a.skb().size(); ++k) {
      ASSERT_TRUE(a.skb().terms().live(a.skb().at(k).term)) << round;
      ASSERT_GT(a.skb().terms().refs(a.skb().at(k).term), 0U) << round;
    }
    // A functional proposition has at most one believed value per key
    // (a negation beside it, B not (door-state d open), is consistent).
    for (std::size_t k = 0; k < a.skb().size(); ++k) {
      const Fact& f = a.skb().at(k);
      if (f.depth != 1 || f.pred != Predicate::kHolds || f.eval || f.pred_negated) continue;
      const acl::TermView t = a.skb().terms().view(f.term);
      if (!is_functional(proposition_kind(t)) || is_query_pattern(t)) continue;
      for (std::size_t m2 = k + 1; m2 < a.skb().size(); ++m2) {
        const Fact& g = a.skb().at(m2);
        if (g.depth != 1 || g.pred != Predicate::kHolds || g.eval || g.pred_negated) continue;
        ASSERT_FALSE(same_key(t, a.skb().terms().view(g.term))) << round;
      }
    }
  }
  EXPECT_GT(a.bridge().counters().not_understood_sent, 0U);
  EXPECT_GT(a.counters().skill_started, 5U);  // the storm also drove real work
  // Afterwards a clean request from a fresh peer is still served.
  arm.outcome = SkillStatus::kRunning;
  for (int i = 0; i < 20; ++i) {
    a.step(w.now());
    w.advance(10);
  }
  const TermSlot act = open_door("door-9");
  ASSERT_TRUE(peer.believe_capable(a.id(), "open-door"));
  ASSERT_EQ(a.active_action(), kNoTerm);
  ASSERT_TRUE(a.healthy());
  ASSERT_NE(peer.desire(act.root()), kNoTerm);
  w.run(4);
  EXPECT_TRUE(has(a, I(a.id()).done(ref(a, act))));
  EXPECT_TRUE(has(peer, B(peer.id()).I(a.id()).done(ref(peer, act))));
}

TEST(TaskEntry, StepTaskStampsUtcAndReportsAlive) {
  World w;
  TestAgent& a = w.add("agenda");
  TestAgent& b = w.add("manip");
  ASSERT_TRUE(a.believe_capable(b.id(), "stop"));
  w.bus().seal();
  w.bus().enable_tap(true);
  rt::Supervisor sup;
  const rt::EntitySupervision ent{"agenda", 1, true, false, false};
  ASSERT_TRUE(sup.configure(&ent, 1, 1, 0));
  constexpr std::int64_t kUtcOffsetMs = 1'780'000'000'000;
  a.set_utc_offset_ms(kUtcOffsetMs);
  const TermSlot stop = term([](acl::TermWriter& t) { return write_stop(t); });
  ASSERT_NE(a.desire(stop.root()), kNoTerm);
  const rt::TaskSpec spec = rt::make_task<&CasAgent::step_task>("agenda", 1, 500, a);
  rt::TaskContext tc(sup, 0, 0, 5'000'000'000, 5'000'000'000);  // 5 s after the loop started
  spec.fn(spec.self, tc);
  EXPECT_EQ(sup.status(0).alive_this_window, 1U);
  acl::AclMessage m;
  ASSERT_TRUE(w.bus().drain_tap(0, m));
  EXPECT_EQ(m.performative, Performative::kRequest);
  EXPECT_EQ(acl::timestamp_ms(m), kUtcOffsetMs + 5'000);
}

}  // namespace
}  // namespace marca::agents::cas::test
