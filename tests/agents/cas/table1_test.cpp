// One test per row of Table 1 (MARCA paper): two real agents over a real
// AclBus; after each act both the sender's and the receiver's SKB are checked
// fact by fact.
#include <gtest/gtest.h>

#include "harness.hpp"

namespace marca::agents::cas::test {
namespace {

using acl::Performative;

// A asks, B can open doors with a (fake) robotic unit.
struct Pair : ::testing::Test {
  World w;
  TestAgent& a = w.add("agenda");
  TestAgent& b = w.add("manip");
  FakeUnit arm{"arm", SkillKind::kRobotic, {ActionKind::kOpenDoor}};
  TermSlot act = open_door("door-3");
  AgentId A = a.id();
  AgentId Bid = b.id();

  void SetUp() override {
    w.bus().enable_tap(true);
    ASSERT_TRUE(b.add_skill_unit(arm));
    ASSERT_TRUE(b.add_capability("open-door"));
    ASSERT_TRUE(a.believe_capable(Bid, "open-door"));
  }
  TermRef ra() const { return ref(a, act); }
  TermRef rb() const { return ref(b, act); }
  // A desires the action and the request reaches B (not yet processed by B).
  void request_reaches_b() {
    ASSERT_NE(a.desire(act.root()), kNoTerm);
    w.run(1, &b);
    ASSERT_EQ(w.bus().pending(Bid), 1U);
  }
};

TEST_F(Pair, InformSenderDropsDesireReceiverBelieves) {
  const TermSlot phi = term([](acl::TermWriter& t) { return write_door_state(t, "door-3", "closed"); });
  ASSERT_TRUE(a.believe(phi.root()));
  // Trigger +D_i B_j φ.
  ASSERT_TRUE(a.bridge().add(D(A).B(Bid).holds(ref(a, phi))));
  w.run(3);
  EXPECT_FALSE(has(a, D(A).B(Bid).holds(ref(a, phi))));  // sender: -D_i B_j φ
  EXPECT_TRUE(has(a, B(A).holds(ref(a, phi))));           // still believes it
  EXPECT_TRUE(has(b, B(Bid).holds(ref(b, phi))));         // receiver: +B_j φ
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kInform)], 1U);
}

TEST_F(Pair, InformPreconditionFailsWhenSenderDoesNotBelieve) {
  const TermSlot phi = term([](acl::TermWriter& t) { return write_door_state(t, "door-3", "open"); });
  const TermRef p = a.skb().terms().intern(phi.root());
  ASSERT_TRUE(a.bridge().add(D(A).B(Bid).holds(p)));
  w.run(3);
  EXPECT_EQ(a.bridge().counters().precondition_refused, 1U);
  EXPECT_EQ(a.bridge().log_latest().reason, "B_i phi does not hold");
  EXPECT_EQ(b.iai().counters().received, 0U);
  EXPECT_TRUE(forgotten(b, phi));
  // Nothing would ever act on the desire again (a later +B_i φ is no
  // trigger): it is dropped instead of pinning its term in the SKB.
  EXPECT_TRUE(forgotten(a, phi));
  const ActResult r = a.bridge().inform(Bid, Formula{Predicate::kHolds, false, p}, w.now());
  EXPECT_EQ(r.code, ActResult::Code::kPrecondition);
}

TEST_F(Pair, RequestAcceptedThenAgree) {
  request_reaches_b();
  EXPECT_TRUE(has(a, D(A).done(ra())));
  EXPECT_TRUE(has(a, B(A).B(Bid).D(A).done(ra())));  // sender: +B_i B_j D_i Done(a)
  ASSERT_TRUE(w.deliver_one(b));
  EXPECT_TRUE(has(b, B(Bid).D(A).done(rb())));  // receiver: +B_j D_i Done(a)
  EXPECT_TRUE(has(b, I(Bid).done(rb())));       // Accept: +I_j Done(a)
  EXPECT_FALSE(has(b, B(Bid).B(A).I(Bid).done(rb())));  // agree not yet sent
  w.run(3);  // +I_j Done(a) triggers agree
  // agree row: sender +B_i B_j I_i Done(a); receiver +B_j I_i Done(a), +B_j Feasible(a).
  EXPECT_TRUE(has(b, B(Bid).B(A).I(Bid).done(rb())));
  EXPECT_TRUE(has(a, B(A).I(Bid).done(ra())));
  EXPECT_TRUE(has(a, B(A).feasible(ra())));
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kAgree)], 1U);
  EXPECT_EQ(arm.starts, 1);
  EXPECT_EQ(arm.last.label.view(), "door-3");
  EXPECT_EQ(b.active_action(), rb());
}

TEST_F(Pair, RequestRejectedThenRefuse) {
  b.feasible_now = false;  // B's policy rejects
  request_reaches_b();
  ASSERT_TRUE(w.deliver_one(b));
  EXPECT_TRUE(has(b, B(Bid).D(A).done(rb())));
  EXPECT_FALSE(has(b, I(Bid).done(rb())));
  EXPECT_TRUE(has(b, D(Bid).B(A).Not().I(Bid).done(rb())));  // Reject: +D_j B_i ¬I_j Done(a)
  const TermRef x = rb();
  const std::uint64_t seen = b.skb().journal().last_seq();
  w.run(3);  // which triggers refuse
  // refuse row: sender +B_i B_j ¬I_i Done(a); receiver +B_j ¬I_i Done(a).
  // The sender made its effect, then, having nothing left to do with a,
  // forgot the task (so a later request is answered afresh).
  const SkbJournal& j = b.skb().journal();
  ASSERT_GE(j.last_seq(), seen + 4U);
  EXPECT_EQ(j.find(seen + 1)->fact, B(Bid).B(A).Not().I(Bid).done(x));
  EXPECT_TRUE(j.find(seen + 1)->added);
  EXPECT_EQ(j.find(seen + 2)->fact, D(Bid).B(A).Not().I(Bid).done(x));  // trigger desire satisfied
  EXPECT_FALSE(j.find(seen + 2)->added);
  EXPECT_EQ(j.find(seen + 3)->fact, B(Bid).D(A).done(x));  // the request is answered
  EXPECT_FALSE(j.find(seen + 3)->added);
  EXPECT_EQ(j.find(seen + 4)->fact, B(Bid).B(A).Not().I(Bid).done(x));  // forgotten
  EXPECT_FALSE(j.find(seen + 4)->added);
  EXPECT_TRUE(forgotten(b, act));
  EXPECT_TRUE(has(a, B(A).Not().I(Bid).done(ra())));
  EXPECT_FALSE(has(a, B(A).B(Bid).D(A).done(ra())));  // answered: no record of a pending request
  EXPECT_FALSE(has(a, B(A).I(Bid).done(ra())));
  EXPECT_TRUE(has(a, D(A).done(ra())));  // Table 1 leaves A's desire to A's policy
  EXPECT_EQ(a.failed, 1);
  EXPECT_EQ(a.last_failure, "not feasible now");
  EXPECT_EQ(arm.starts, 0);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kRefuse)], 1U);
}

TEST_F(Pair, AgreeAndRefusePreconditions) {
  const TermRef x = b.skb().terms().intern(act.root());
  // Nobody asked B: B_i D_j Done(a) fails for both.
  EXPECT_EQ(b.bridge().agree(A, x, w.now()).code, ActResult::Code::kPrecondition);
  EXPECT_EQ(b.bridge().refuse(A, x, "no", w.now()).code, ActResult::Code::kPrecondition);
  EXPECT_EQ(b.bridge().log_latest().reason, "B_i D_j Done(a) does not hold");
  EXPECT_EQ(b.bridge().counters().precondition_refused, 2U);
  w.run(2);
  EXPECT_EQ(a.iai().counters().received, 0U);
}

TEST_F(Pair, FailureOfAnAgreedRequest) {
  request_reaches_b();
  w.run(3);
  ASSERT_TRUE(has(b, B(Bid).B(A).I(Bid).done(rb())));
  arm.outcome = SkillStatus::kFailed;
  w.run(1, &a);  // B's unit fails: -I_i Done(a) triggers failure
  EXPECT_FALSE(has(b, I(Bid).done(rb())));
  EXPECT_FALSE(has(b, B(Bid).B(A).I(Bid).done(rb())));  // sender: ¬B_i B_j I_i Done(a)
  EXPECT_TRUE(forgotten(b, act));  // and B forgets the task
  w.run(2);
  EXPECT_TRUE(has(a, B(A).Not().I(Bid).done(ra())));  // receiver: +B_j ¬I_i Done(a)
  EXPECT_TRUE(has(a, B(A).Not().feasible(ra())));     // receiver: +B_j ¬Feasible(a)
  EXPECT_FALSE(has(a, B(A).I(Bid).done(ra())));       // the agree's belief is revised
  EXPECT_FALSE(has(a, B(A).feasible(ra())));
  EXPECT_EQ(a.failed, 1);
  EXPECT_EQ(a.last_failure, "skill unit failed");
}

TEST_F(Pair, FailurePreconditionNeedsAnAgreedRequest) {
  const TermRef x = b.skb().terms().intern(act.root());
  EXPECT_EQ(b.bridge().failure(A, x, "x", w.now()).code, ActResult::Code::kPrecondition);
  EXPECT_EQ(b.bridge().log_latest().reason, "B_i B_j I_i Done(a) does not hold");
}

TEST_F(Pair, QueryRefAnsweredWithInform) {
  // B is the World Modeller here: it believes a pose and evaluates poses.
  const TermSlot p1 = pose("p1", 0.2, 12.3, 0.5, true);
  ASSERT_TRUE(b.believe(p1.root()));
  ASSERT_TRUE(b.add_evaluation("pose"));
  ASSERT_TRUE(a.believe_capable(Bid, "pose", true));
  const TermSlot beta = term([](acl::TermWriter& t) {
    (void)t.open();
    (void)t.symbol("pose");
    (void)t.symbol("p1");
    (void)t.close();
    return t.finish();
  });
  ASSERT_NE(a.want_to_know(beta.root()), kNoTerm);  // +D_i Done(Eval(β))
  w.run(1, &b);
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kQueryRef)], 1U);
  ASSERT_TRUE(w.deliver_one(b));
  EXPECT_TRUE(has(b, D(Bid).B(Bid).eval(ref(b, beta))));  // receiver: +D_j B_j Eval(β)
  w.run(3);
  EXPECT_FALSE(has(b, D(Bid).B(Bid).eval(ref(b, beta))));  // evaluated and answered
  EXPECT_TRUE(has(a, B(A).holds(ref(a, p1))));              // the answer, believed
  EXPECT_FALSE(has(a, D(A).done_eval(ref(a, beta))));       // the desire to know is met
  EXPECT_EQ(a.iai().open_count(), 0U);
  EXPECT_EQ(b.iai().open_count(), 0U);
}

TEST_F(Pair, QueryIfAnsweredNegatively) {
  const TermSlot closed = term([](acl::TermWriter& t) { return write_door_state(t, "door-3", "closed"); });
  const TermSlot open = term([](acl::TermWriter& t) { return write_door_state(t, "door-3", "open"); });
  ASSERT_TRUE(b.believe(closed.root()));
  ASSERT_TRUE(b.add_evaluation("door-state"));
  ASSERT_TRUE(a.believe_capable(Bid, "door-state", true));
  const TermRef beta = a.skb().terms().intern(open.root());
  EXPECT_TRUE(a.bridge().query(Bid, beta, Performative::kQueryIf, w.now()).sent());
  w.run(3);
  EXPECT_TRUE(has(a, B(A).Not().holds(ref(a, open))));
  EXPECT_FALSE(has(a, B(A).holds(ref(a, open))));
}

TEST_F(Pair, QueryPreconditions) {
  const TermSlot beta = term([](acl::TermWriter& t) {
    (void)t.open();
    (void)t.symbol("pose");
    (void)t.string("p9");
    (void)t.close();
    return t.finish();
  });
  const TermRef q = a.skb().terms().intern(beta.root());
  // B_i Agent(j, Eval(β)) fails.
  EXPECT_EQ(a.bridge().query(Bid, q, Performative::kQueryRef, w.now()).code,
            ActResult::Code::kPrecondition);
  // ¬B_i Agent(i, Eval(β)) fails: A can evaluate poses itself.
  ASSERT_TRUE(a.add_evaluation("pose"));
  ASSERT_TRUE(a.believe_capable(Bid, "pose", true));
  const ActResult r = a.bridge().query(Bid, q, Performative::kQueryRef, w.now());
  EXPECT_EQ(r.code, ActResult::Code::kPrecondition);
  EXPECT_EQ(r.reason, "not B_i Agent(i,Eval(beta)) fails: the sender can evaluate it");
}

TEST_F(Pair, QueryOfTheUnknownIsAnsweredWithFailure) {
  ASSERT_TRUE(b.add_evaluation("pose"));
  ASSERT_TRUE(a.believe_capable(Bid, "pose", true));
  const TermSlot beta = term([](acl::TermWriter& t) {
    (void)t.open();
    (void)t.symbol("pose");
    (void)t.string("nowhere");
    (void)t.close();
    return t.finish();
  });
  ASSERT_NE(a.want_to_know(beta.root()), kNoTerm);
  w.run(4);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kFailure)], 1U);
  EXPECT_FALSE(has(a, D(A).done_eval(ref(a, beta))));
  EXPECT_EQ(a.iai().open_count(), 0U);
}

TEST_F(Pair, CancelFromTheOnlyDesirerRetractsTheIntention) {
  request_reaches_b();
  w.run(3);
  ASSERT_TRUE(has(b, I(Bid).done(rb())));
  ASSERT_TRUE(a.drop_desire(ra()));  // trigger -D_i Done(a)
  w.run(1, &b);
  // sender: its record of the request and of B's agreement are void.
  EXPECT_FALSE(has(a, B(A).B(Bid).D(A).done(ra())));
  EXPECT_FALSE(has(a, B(A).I(Bid).done(ra())));
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kCancel)], 1U);
  ASSERT_TRUE(w.deliver_one(b));
  EXPECT_FALSE(has(b, B(Bid).D(A).done(rb())));  // receiver: ¬B_j D_i Done(a)
  EXPECT_FALSE(has(b, I(Bid).done(rb())));       // and ¬I_j Done(a): nobody else desires it
  w.run(3);
  EXPECT_EQ(arm.cancels, 1);
  EXPECT_EQ(b.active_action(), kNoTerm);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kFailure)], 0U);
  EXPECT_TRUE(forgotten(a, act));
  EXPECT_TRUE(forgotten(b, act));
  EXPECT_EQ(a.iai().open_count(), 0U);
  EXPECT_EQ(b.iai().open_count(), 0U);
}

TEST_F(Pair, CancelPreconditions) {
  const TermRef x = a.skb().terms().intern(act.root());
  EXPECT_EQ(a.bridge().cancel(Bid, x, w.now()).code, ActResult::Code::kPrecondition);
  EXPECT_EQ(a.bridge().log_latest().reason, "B_i B_j D_i Done(a) does not hold");
  // Done(a) already: nothing to cancel.
  request_reaches_b();
  ASSERT_TRUE(a.bridge().add(B(A).done(ra())));
  EXPECT_EQ(a.bridge().cancel(Bid, ra(), w.now()).code, ActResult::Code::kPrecondition);
  EXPECT_EQ(a.bridge().log_latest().reason, "Done(a) already holds");
}

// Three agents: A and C both want B to open the door.
struct Shared : Pair {
  TestAgent& c = w.add("sentry");
  AgentId C = c.id();
  void SetUp() override {
    Pair::SetUp();
    ASSERT_TRUE(c.believe_capable(Bid, "open-door"));
  }
};

TEST_F(Shared, CancelWhileAnotherAgentStillDesiresKeepsTheIntention) {
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  ASSERT_NE(c.desire(act.root()), kNoTerm);
  w.run(4);
  ASSERT_TRUE(has(b, I(Bid).done(rb())));
  ASSERT_TRUE(has(b, B(Bid).B(A).I(Bid).done(rb())));
  ASSERT_TRUE(has(b, B(Bid).B(C).I(Bid).done(rb())));  // both got an agree
  EXPECT_TRUE(has(c, B(C).I(Bid).done(ref(c, act))));
  EXPECT_EQ(arm.starts, 1);

  ASSERT_TRUE(a.drop_desire(ra()));
  w.run(4);
  EXPECT_FALSE(has(b, B(Bid).D(A).done(rb())));
  EXPECT_TRUE(has(b, B(Bid).D(C).done(rb())));
  EXPECT_TRUE(has(b, I(Bid).done(rb())));  // C still desires it
  EXPECT_EQ(arm.cancels, 0);
  EXPECT_TRUE(forgotten(a, act));

  ASSERT_TRUE(c.drop_desire(ref(c, act)));
  w.run(4);
  EXPECT_FALSE(has(b, I(Bid).done(rb())));
  EXPECT_EQ(arm.cancels, 1);
  EXPECT_TRUE(forgotten(b, act));
  EXPECT_TRUE(forgotten(c, act));
}

TEST_F(Pair, RequestPreconditions) {
  const TermRef x = a.skb().terms().intern(act.root());
  const TermSlot other = go_to("Ana's office");
  const TermRef y = a.skb().terms().intern(other.root());
  // B_i Agent(j, a) fails: nobody told A that B can go places.
  ActResult r = a.bridge().request(Bid, y, w.now());
  EXPECT_EQ(r.code, ActResult::Code::kPrecondition);
  EXPECT_EQ(r.reason, "B_i Agent(j,a) does not hold");
  // ¬B_i B_j D_i Done(a) fails on a second request.
  EXPECT_TRUE(a.bridge().request(Bid, x, w.now()).sent());
  r = a.bridge().request(Bid, x, w.now());
  EXPECT_EQ(r.reason, "B_i B_j D_i Done(a) already holds");
  // ¬B_i Agent(i, a) fails: A can open doors itself, so it does not ask.
  ASSERT_TRUE(a.add_capability("open-door"));
  const TermSlot other_door = open_door("door-4");
  const TermRef z = a.skb().terms().intern(other_door.root());
  r = a.bridge().request(Bid, z, w.now());
  EXPECT_EQ(r.code, ActResult::Code::kPrecondition);
  EXPECT_EQ(r.reason, "not B_i Agent(i,a) fails: the sender can do it");
  EXPECT_EQ(a.bridge().counters().precondition_refused, 3U);
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kRequest)], 1U);
  EXPECT_EQ(w.bus().pending(Bid), 1U);  // only the one good request went out
}

TEST_F(Pair, DesireOfOwnCapabilityIsIntendedNotRequested) {
  FakeUnit own{"own-arm", SkillKind::kRobotic, {ActionKind::kOpenDoor}};
  ASSERT_TRUE(a.add_skill_unit(own));
  ASSERT_TRUE(a.add_capability("open-door"));
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(2);
  EXPECT_TRUE(has(a, I(A).done(ra())));
  EXPECT_EQ(own.starts, 1);
  EXPECT_EQ(b.iai().counters().received, 0U);
  own.outcome = SkillStatus::kDone;
  w.run(2);
  EXPECT_TRUE(forgotten(a, act));  // own desire achieved, all of it forgotten
}

// Table 1 has no act that ends a refused exchange. Neither side may keep a
// fact that makes the next request of the same action go unanswered: the
// refuser's B_j B_i ¬I_j Done(a) blocked its second refuse (precondition
// ¬B_j B_i ¬I_j Done(a)), the requester's B_i B_j D_i Done(a) blocked the
// request itself (precondition ¬B_i B_j D_i Done(a)).
TEST_F(Pair, RefusedRequestIsAnsweredAgainWhenAskedAgain) {
  b.feasible_now = false;
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(4);
  ASSERT_EQ(a.failed, 1);
  // A's policy gives up and later wants it again: drop, desire.
  ASSERT_TRUE(a.drop_desire(ra()));
  w.run(2);
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kCancel)], 0U);
  EXPECT_EQ(a.bridge().counters().precondition_refused, 0U);  // no cancel was even tried
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(4);
  EXPECT_EQ(b.bridge().counters().received[static_cast<std::size_t>(Performative::kRequest)], 2U);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kRefuse)], 2U);
  EXPECT_EQ(b.bridge().counters().precondition_refused, 0U);
  EXPECT_EQ(a.failed, 2);
  EXPECT_EQ(a.iai().open_count(), 0U);
  EXPECT_EQ(b.iai().open_count(), 0U);
  EXPECT_TRUE(forgotten(b, act));
}

TEST_F(Pair, RefusedRequestRequestedAgainIsAgreed) {
  b.feasible_now = false;
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(4);
  ASSERT_EQ(a.failed, 1);
  ASSERT_TRUE(has(a, D(A).done(ra())));  // A keeps its desire (its policy)
  b.feasible_now = true;                // the door became openable
  // A asks again for the desire it kept: the precondition holds now.
  ASSERT_TRUE(a.bridge().request(Bid, ra(), w.now()).sent());
  EXPECT_TRUE(has(a, B(A).B(Bid).D(A).done(ra())));
  EXPECT_FALSE(has(a, B(A).Not().I(Bid).done(ra())));  // the old answer is superseded
  w.run(4);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kAgree)], 1U);
  EXPECT_TRUE(has(a, B(A).I(Bid).done(ra())));
  EXPECT_TRUE(has(a, B(A).feasible(ra())));
  EXPECT_TRUE(has(b, I(Bid).done(rb())));
  EXPECT_TRUE(has(b, B(Bid).B(A).I(Bid).done(rb())));
  EXPECT_FALSE(has(b, B(Bid).B(A).Not().I(Bid).done(rb())));  // no contradicting belief
  EXPECT_EQ(arm.starts, 1);
  arm.outcome = SkillStatus::kDone;
  w.run(4);
  EXPECT_TRUE(forgotten(a, act));
  EXPECT_TRUE(forgotten(b, act));
}

TEST_F(Pair, RequestAfterARefuseCanBeCancelled) {
  b.feasible_now = false;
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(4);
  b.feasible_now = true;
  ASSERT_TRUE(a.bridge().request(Bid, ra(), w.now()).sent());
  // The user aborts before B answers: the cancel must go out (a lingering
  // B_i ¬I_j Done(a) made it "j already gave up").
  ASSERT_TRUE(a.drop_desire(ra()));
  w.run(1, &b);
  EXPECT_EQ(a.bridge().counters().sent[static_cast<std::size_t>(Performative::kCancel)], 1U);
  w.run(4);
  EXPECT_FALSE(has(b, I(Bid).done(rb())));
  EXPECT_EQ(arm.cancels, 1);
  EXPECT_TRUE(forgotten(a, act));
  EXPECT_TRUE(forgotten(b, act));
}

TEST_F(Pair, FailedRequestCanBeRequestedAgain) {
  request_reaches_b();
  w.run(3);
  arm.outcome = SkillStatus::kFailed;
  w.run(3);
  ASSERT_EQ(a.failed, 1);
  EXPECT_FALSE(has(a, B(A).B(Bid).D(A).done(ra())));  // j forgot the request, so does i
  arm.outcome = SkillStatus::kRunning;
  ASSERT_TRUE(a.bridge().request(Bid, ra(), w.now()).sent());
  w.run(3);
  EXPECT_TRUE(has(a, B(A).I(Bid).done(ra())));
  EXPECT_TRUE(has(a, B(A).feasible(ra())));          // the agree revises ¬Feasible(a)
  EXPECT_FALSE(has(a, B(A).Not().feasible(ra())));
  EXPECT_EQ(arm.starts, 2);
}

TEST_F(Pair, LeftoverRefuseDesireDoesNotSwallowTheNextRefuse) {
  // A refuse that never went out leaves D_j B_i ¬I_j Done(a) behind (here
  // its precondition failed: nothing was requested yet).
  const TermRef x = b.skb().terms().intern(act.root());
  ASSERT_TRUE(b.bridge().add(D(Bid).B(A).Not().I(Bid).done(x)));
  w.run(1, &a);
  ASSERT_TRUE(has(b, D(Bid).B(A).Not().I(Bid).done(x)));
  b.feasible_now = false;
  ASSERT_NE(a.desire(act.root()), kNoTerm);
  w.run(4);
  EXPECT_EQ(b.bridge().counters().sent[static_cast<std::size_t>(Performative::kRefuse)], 1U);
  EXPECT_EQ(a.failed, 1);
  EXPECT_EQ(a.last_failure, "not feasible now");
}

}  // namespace
}  // namespace marca::agents::cas::test
