// The ontology's newer terms and rules at work in real agents: functional
// beliefs replace older values (the SKB stays bounded however often a pose is
// told), the Sentry's and Plan Sequencer's terms are known but answered
// not-understood by a bridge they reach, (at X Y) and (parent P Q) queries,
// and reasons that outlive the caller's buffer.
#include <gtest/gtest.h>

#include <string>

#include "harness.hpp"

namespace marca::agents::cas::test {
namespace {

using acl::Performative;
using acl::TermWriter;

std::size_t sent(const CasAgent& a, Performative p) {
  return a.bridge().counters().sent[static_cast<std::size_t>(p)];
}

// Builds (head args...) from a lambda writing the arguments.
template <typename F>
TermSlot list(std::string_view head, F&& args) {
  return term([&](TermWriter& w) {
    (void)w.open();
    (void)w.symbol(head);
    args(w);
    (void)w.close();
    return w.finish();
  });
}

TermSlot at(std::string_view who, std::string_view place) {
  return list("at", [&](TermWriter& w) {
    (void)w.symbol(who);
    (void)w.string(place);
  });
}

TermSlot pattern(std::string_view head, std::string_view first, bool symbol = true) {
  return list(head, [&](TermWriter& w) { (void)(symbol ? w.symbol(first) : w.string(first)); });
}

// Beliefs B_me (head first ...) in `a`'s SKB, negated ones included.
std::size_t beliefs_about(const CasAgent& a, std::string_view head, std::string_view first) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.skb().size(); ++k) {
    const Fact& f = a.skb().at(k);
    if (f.depth != 1 || f.prefix[0].op != Modality::kBelief || f.pred != Predicate::kHolds) continue;
    const acl::TermView t = a.skb().terms().view(f.term);
    if (head_of(t) == head && t.child(1).text() == first) ++n;
  }
  return n;
}

void raw(World& w, AgentId from, AgentId to, Performative p, const TermSlot& content,
         std::string_view reply_with = "x1") {
  acl::AclMessage m;
  m.performative = p;
  m.sender = from;
  (void)m.receivers.add(to);
  (void)m.reply_with.assign(reply_with);
  (void)m.conversation_id.assign("raw");
  TermWriter tw(m.content);
  ASSERT_EQ(copy_term(content.root(), tw), acl::TermStatus::kOk);
  ASSERT_EQ(tw.finish(), acl::TermStatus::kOk);
  ASSERT_TRUE(w.bus().send(m).ok());
}

// ---- the ontology itself ----

TEST(Ontology, FiltersTermsAreKnownAndChecked) {
  const TermSlot inhibit = list("inhibit", [](TermWriter& w) {
    (void)w.symbol("obstacle-stop");
    (void)w.symbol(":for");
    (void)w.open();
    (void)w.symbol("dock");
    (void)w.string("charger");
    (void)w.close();
    (void)w.symbol(":max-s");
    (void)w.integer(20);
  });
  EXPECT_EQ(action_kind(inhibit.root()), ActionKind::kInhibit);
  EXPECT_TRUE(check_action(inhibit.root()).ok);
  EXPECT_TRUE(check_action(list("inhibit", [](TermWriter& w) { (void)w.symbol("collision"); }).root()).ok);
  EXPECT_EQ(check_action(list("inhibit", [](TermWriter&) {}).root()).reason, "inhibit takes a reflex name");
  EXPECT_EQ(check_action(list("inhibit", [](TermWriter& w) {
                           (void)w.symbol("collision");
                           (void)w.symbol(":max-s");
                         }).root())
                .reason,
            "inhibit: keyword without value");
  EXPECT_FALSE(check_action(list("inhibit", [](TermWriter& w) {
                              (void)w.symbol("collision");
                              (void)w.symbol(":for");
                              (void)w.string("charger");
                            }).root())
                   .ok);
  const TermSlot resume = list("resume", [](TermWriter&) {});
  EXPECT_EQ(action_kind(resume.root()), ActionKind::kResume);
  EXPECT_TRUE(check_action(resume.root()).ok);
  EXPECT_EQ(check_action(list("resume", [](TermWriter& w) { (void)w.integer(1); }).root()).reason,
            "resume takes no argument");
  EXPECT_EQ(to_string(ActionKind::kInhibit), "inhibit");
  EXPECT_EQ(to_string(ActionKind::kResume), "resume");
  EXPECT_TRUE(pre_bridge(ActionKind::kInhibit));
  EXPECT_TRUE(pre_bridge(ActionKind::kResume));
  EXPECT_FALSE(pre_bridge(ActionKind::kGoTo));
  // Neither is a plan goal or a plan step.
  EXPECT_FALSE(check_action(list("plan", [](TermWriter& w) {
                              (void)w.open();
                              (void)w.symbol("resume");
                              (void)w.close();
                            }).root())
                   .ok);
  EXPECT_FALSE(check_action(list("execute-plan", [](TermWriter& w) {
                              (void)write_go_to(w, "p1", true);
                              (void)w.open();
                              (void)w.symbol("resume");
                              (void)w.close();
                            }).root())
                   .ok);

  const TermSlot alert = pattern("alert", "collision");
  const TermSlot cleared = pattern("alert-cleared", "collision");
  EXPECT_EQ(proposition_kind(alert.root()), PropositionKind::kAlert);
  EXPECT_EQ(proposition_kind(cleared.root()), PropositionKind::kAlertCleared);
  EXPECT_TRUE(check_proposition(alert.root()).ok);
  EXPECT_TRUE(check_proposition(cleared.root()).ok);
  EXPECT_EQ(check_proposition(list("alert", [](TermWriter&) {}).root()).reason, "alert takes one alert name");
  EXPECT_FALSE(check_proposition(pattern("alert", "collision", false).root()).ok);  // a name, not words
  EXPECT_TRUE(pre_bridge(PropositionKind::kAlert));
  EXPECT_TRUE(pre_bridge(PropositionKind::kAlertCleared));
  EXPECT_FALSE(pre_bridge(PropositionKind::kPose));
  EXPECT_EQ(to_string(PropositionKind::kAlertCleared), "alert-cleared");
}

TEST(Ontology, PlaceHierarchyAtPatternsAndFunctionalHeads) {
  const TermSlot parent = list("parent", [](TermWriter& w) {
    (void)w.string("desk-3");
    (void)w.string("Ana's office");
  });
  EXPECT_EQ(proposition_kind(parent.root()), PropositionKind::kParent);
  EXPECT_TRUE(check_proposition(parent.root()).ok);
  EXPECT_TRUE(check_proposition(pattern("parent", "desk-3", false).root()).ok);
  EXPECT_EQ(check_proposition(list("parent", [](TermWriter& w) {
                                (void)w.string("desk-3");
                                (void)w.integer(4);
                              }).root())
                .reason,
            "parent takes place and parent place");
  EXPECT_TRUE(check_proposition(pattern("at", "robot").root()).ok);  // query-ref (at robot)
  EXPECT_TRUE(check_proposition(at("robot", "Ana's office").root()).ok);
  EXPECT_TRUE(is_query_pattern(pattern("at", "robot").root()));
  EXPECT_TRUE(is_query_pattern(pattern("pose", "p1").root()));
  EXPECT_FALSE(is_query_pattern(at("robot", "Ana's office").root()));
  for (PropositionKind k : {PropositionKind::kPose, PropositionKind::kDoorState, PropositionKind::kEnergy,
                            PropositionKind::kAt, PropositionKind::kParent}) {
    EXPECT_TRUE(is_functional(k)) << to_string(k);
  }
  EXPECT_FALSE(is_functional(PropositionKind::kLabel));
  EXPECT_FALSE(is_functional(PropositionKind::kRoute));
  EXPECT_TRUE(same_key(pose("p1", 1, 2, 0, true).root(), pose("p1", 3, 4, 1, true).root()));
  EXPECT_FALSE(same_key(pose("p1", 1, 2, 0, true).root(), pose("p1", 1, 2, 0, false).root()));
  EXPECT_FALSE(same_key(pose("p1", 1, 2, 0, true).root(), pose("p2", 1, 2, 0, true).root()));
}

TEST(Ontology, ContentChecksPerPerformativeForTools) {
  const TermSlot go = go_to("p1", true);
  const TermSlot refused = term([](TermWriter& w) {
    (void)w.open();
    (void)write_go_to(w, "p1", true);
    (void)w.string("busy");
    (void)w.close();
    return w.finish();
  });
  const TermSlot eval_failed = term([](TermWriter& w) {
    (void)w.open();
    (void)w.open();
    (void)w.symbol("eval");
    (void)w.open();
    (void)w.symbol("pose");
    (void)w.symbol("p1");
    (void)w.close();
    (void)w.close();
    (void)w.string("cannot evaluate");
    (void)w.close();
    return w.finish();
  });
  const TermSlot done = list("done", [](TermWriter& w) { (void)write_go_to(w, "p1", true); });
  const TermSlot not_open = list("not", [](TermWriter& w) { (void)write_door_state(w, "door-3", "open"); });
  const TermSlot nu = list("request", [](TermWriter& w) { (void)w.string("unknown action"); });
  const TermSlot resume_done = list("done", [](TermWriter& w) {
    (void)w.open();
    (void)w.symbol("resume");
    (void)w.close();
  });
  EXPECT_TRUE(check_content(Performative::kRequest, go.root()).ok);
  EXPECT_TRUE(check_content(Performative::kCancel, go.root()).ok);
  EXPECT_TRUE(check_content(Performative::kAgree, go.root()).ok);
  EXPECT_TRUE(check_content(Performative::kRefuse, refused.root()).ok);
  EXPECT_TRUE(check_content(Performative::kRefuse, go.root()).ok);
  EXPECT_TRUE(check_content(Performative::kFailure, eval_failed.root()).ok);
  EXPECT_TRUE(check_content(Performative::kInform, done.root()).ok);
  EXPECT_TRUE(check_content(Performative::kInform, not_open.root()).ok);
  EXPECT_TRUE(check_content(Performative::kInform, resume_done.root()).ok);
  EXPECT_TRUE(check_content(Performative::kInform, pattern("alert", "collision").root()).ok);
  EXPECT_TRUE(check_content(Performative::kQueryIf, at("robot", "Ana's office").root()).ok);
  EXPECT_TRUE(check_content(Performative::kQueryRef, pattern("at", "robot").root()).ok);
  EXPECT_TRUE(check_content(Performative::kNotUnderstood, nu.root()).ok);
  EXPECT_EQ(check_content(Performative::kRequest, done.root()).reason, "unknown action");
  EXPECT_EQ(check_content(Performative::kQueryRef, go.root()).reason, "unknown proposition");
  EXPECT_EQ(check_content(Performative::kCfp, go.root()).reason, "performative outside the MARCA vocabulary");
  EXPECT_EQ(check_content(Performative::kInform, acl::TermView{}).reason, "empty content");
  EXPECT_FALSE(check_content(Performative::kNotUnderstood, go.root()).ok);
  const TermSlot two_reasons = term([](TermWriter& w) {
    (void)w.open();
    (void)write_go_to(w, "p1", true);
    (void)w.string("a");
    (void)w.string("b");
    (void)w.close();
    return w.finish();
  });
  EXPECT_EQ(check_content(Performative::kFailure, two_reasons.root()).reason,
            "the reason is one string after the subject");
}

// ---- functional beliefs ----

struct Told : ::testing::Test {
  World w;
  TestAgent& wm = w.add("world");
  TestAgent& nav = w.add("nav");
  AgentId N = nav.id();

  // wm believes p and tells nav.
  void tell(const TermSlot& p) {
    ASSERT_TRUE(wm.believe(p.root()));
    ASSERT_TRUE(wm.bridge().add(D(wm.id()).B(N).holds(ref(wm, p))));
    w.run(2);
  }
};

TEST_F(Told, AHundredPosesLeaveOneBeliefAtEachEnd) {
  const TermSlot other = pose("p1", 5.0, 6.0, 0.0, true);
  tell(other);
  const std::size_t facts_before = nav.skb().size();
  for (int k = 0; k < 100; ++k) tell(pose("robot", 0.1 * k, 2.0, 0.0, true));
  EXPECT_EQ(beliefs_about(nav, "pose", "robot"), 1U);
  EXPECT_EQ(beliefs_about(wm, "pose", "robot"), 1U);  // believe() replaces too
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, pose("robot", 0.1 * 99, 2.0, 0.0, true)))));
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, other))));  // another key is untouched
  EXPECT_EQ(nav.skb().size(), facts_before + 1U);
  EXPECT_EQ(nav.bridge().counters().functional_replaced, 99U);
  EXPECT_TRUE(nav.healthy());
  EXPECT_TRUE(wm.healthy());
  EXPECT_LE(nav.skb().terms().live_count(), 3U);  // old values' terms were freed
}

TEST_F(Told, DoorStateEnergyAndAtReplaceNegationsToo) {
  const TermSlot open3 = term([](TermWriter& t) { return write_door_state(t, "door-3", "open"); });
  const TermSlot closed3 = term([](TermWriter& t) { return write_door_state(t, "door-3", "closed"); });
  const TermSlot open4 = term([](TermWriter& t) { return write_door_state(t, "door-4", "open"); });
  // nav learnt that door-3 is not open (a query-if answer) and that door-4 is.
  const TermRef o3 = nav.skb().terms().intern(open3.root());
  ASSERT_TRUE(nav.bridge().add(B(N).Not().holds(o3)));
  ASSERT_TRUE(nav.believe(open4.root()));
  tell(closed3);
  EXPECT_EQ(beliefs_about(nav, "door-state", "door-3"), 1U);
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, closed3))));
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, open4))));
  tell(term([](TermWriter& t) { return write_energy(t, "robot", 0.8); }));
  tell(term([](TermWriter& t) { return write_energy(t, "robot", 0.7); }));
  EXPECT_EQ(beliefs_about(nav, "energy", "robot"), 1U);
  tell(at("robot", "corridor"));
  tell(at("robot", "Ana's office"));
  EXPECT_EQ(beliefs_about(nav, "at", "robot"), 1U);
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, at("robot", "Ana's office")))));
}

TEST_F(Told, LabelsAndRoutesAccumulate) {
  // A place may have several names: label is not functional.
  tell(term([](TermWriter& t) { return write_label(t, "p1", "Ana's office"); }));
  tell(term([](TermWriter& t) { return write_label(t, "p1", "room 2.14"); }));
  EXPECT_EQ(beliefs_about(nav, "label", "p1"), 2U);
  EXPECT_EQ(nav.bridge().counters().functional_replaced, 0U);
}

// ---- terms for the Sentry's and Plan Sequencer's filters ----

TEST_F(Told, FilterTermsReachingABridgeAreNotUnderstoodAndCounted) {
  w.bus().enable_tap(true);
  w.bus().seal();
  raw(w, wm.id(), N, Performative::kRequest,
      list("inhibit", [](TermWriter& t) { (void)t.symbol("obstacle-stop"); }), "q1");
  raw(w, wm.id(), N, Performative::kRequest, list("resume", [](TermWriter&) {}), "q2");
  raw(w, wm.id(), N, Performative::kInform, pattern("alert", "collision"), "q3");
  raw(w, wm.id(), N, Performative::kInform, pattern("alert-cleared", "collision"), "q4");
  const std::size_t facts_before = nav.skb().size();
  w.run(1, &wm);
  EXPECT_EQ(nav.bridge().counters().pre_bridge_terms, 4U);
  EXPECT_EQ(nav.bridge().counters().not_understood_sent, 4U);
  EXPECT_EQ(nav.skb().size(), facts_before);
  const auto msgs = w.tapped();
  ASSERT_EQ(msgs.size(), 8U);
  EXPECT_EQ(msgs[4].performative, Performative::kNotUnderstood);
  EXPECT_EQ(msgs[4].in_reply_to.view(), "q1");
  EXPECT_EQ(msgs[4].content.root().child(1).text(), "inhibit is for the Sentry's filter");
  EXPECT_EQ(msgs[5].content.root().child(1).text(), "resume is for the Plan Sequencer's filter");
  EXPECT_EQ(msgs[6].content.root().child(1).text(), "alerts are for the Plan Sequencer's filter");
}

TEST_F(Told, RequesterHandlesTheFiltersRepliesAboutResume) {
  // nav asks the "sequencer" (wm here) to resume; the sequencer's filter
  // answers by hand, as agents/plan_sequencer does: agree, inform (done (resume)).
  ASSERT_TRUE(nav.believe_capable(wm.id(), "resume"));
  const TermSlot resume = list("resume", [](TermWriter&) {});
  ASSERT_NE(nav.desire(resume.root()), kNoTerm);
  w.run(1, &wm);
  acl::AclMessage req;
  ASSERT_TRUE(wm.iai().receive(req));
  ASSERT_EQ(req.performative, Performative::kRequest);
  for (Performative p : {Performative::kAgree, Performative::kInform}) {
    acl::AclMessage out;
    out.performative = p;
    out.sender = wm.id();
    (void)out.receivers.add(N);
    Iai::thread_reply_to(req, out);
    TermWriter tw(out.content);
    if (p == Performative::kInform) {
      (void)tw.open();
      (void)tw.symbol("done");
    }
    (void)copy_term(resume.root(), tw);
    if (p == Performative::kInform) (void)tw.close();
    ASSERT_EQ(tw.finish(), acl::TermStatus::kOk);
    ASSERT_TRUE(w.bus().send(out).ok());
  }
  w.run(2, &wm);
  EXPECT_EQ(nav.bridge().counters().not_understood_sent, 0U);
  EXPECT_EQ(nav.bridge().counters().stray_replies, 0U);
  EXPECT_EQ(nav.achieved, 1);
  EXPECT_TRUE(forgotten(nav, resume));
  EXPECT_EQ(nav.iai().open_count(), 0U);
}

// ---- (at X Y) and (parent P Q) queries ----

struct Asked : Told {
  void SetUp() override {
    ASSERT_TRUE(wm.add_evaluation("at"));
    ASSERT_TRUE(wm.add_evaluation("parent"));
    ASSERT_TRUE(nav.believe_capable(wm.id(), "at", true));
    ASSERT_TRUE(nav.believe_capable(wm.id(), "parent", true));
    ASSERT_TRUE(wm.believe(at("robot", "Ana's office").root()));
    ASSERT_TRUE(wm.believe(list("parent", [](TermWriter& t) {
                             (void)t.string("desk-3");
                             (void)t.string("Ana's office");
                           }).root()));
  }
};

TEST_F(Asked, QueryIfAtIsAnsweredBothWays) {
  const TermRef yes = nav.skb().terms().intern(at("robot", "Ana's office").root());
  EXPECT_TRUE(nav.bridge().query(wm.id(), yes, Performative::kQueryIf, w.now()).sent());
  w.run(3);
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, at("robot", "Ana's office")))));
  const TermRef no = nav.skb().terms().intern(at("robot", "kitchen").root());
  EXPECT_TRUE(nav.bridge().query(wm.id(), no, Performative::kQueryIf, w.now()).sent());
  w.run(3);
  EXPECT_TRUE(has(nav, B(N).Not().holds(ref(nav, at("robot", "kitchen")))));
  EXPECT_EQ(wm.bridge().counters().not_understood_sent, 0U);
}

TEST_F(Asked, WantingToKnowPicksQueryRefForAPatternAndQueryIfForAProposition) {
  ASSERT_NE(nav.want_to_know(pattern("at", "robot").root()), kNoTerm);
  w.run(3);
  EXPECT_EQ(sent(nav, Performative::kQueryRef), 1U);
  EXPECT_TRUE(has(nav, B(N).holds(ref(nav, at("robot", "Ana's office")))));
  ASSERT_NE(nav.want_to_know(pattern("parent", "desk-3", false).root()), kNoTerm);
  w.run(3);
  EXPECT_EQ(sent(nav, Performative::kQueryRef), 2U);
  EXPECT_EQ(beliefs_about(nav, "parent", "desk-3"), 1U);
  ASSERT_NE(nav.want_to_know(at("robot", "kitchen").root()), kNoTerm);
  w.run(3);
  EXPECT_EQ(sent(nav, Performative::kQueryIf), 1U);  // a yes/no question is a query-if
  EXPECT_TRUE(has(nav, B(N).Not().holds(ref(nav, at("robot", "kitchen")))));
  EXPECT_EQ(nav.iai().open_count(), 0U);
}

// ---- reasons outlive the caller's buffer ----

struct Reasons : ::testing::Test {
  World w;
  TestAgent& a = w.add("agenda");
  TestAgent& b = w.add("manip");
  FakeUnit arm{"arm", SkillKind::kRobotic, {ActionKind::kOpenDoor}};
  TermSlot act = open_door("door-3");
  void SetUp() override {
    ASSERT_TRUE(b.add_skill_unit(arm));
    ASSERT_TRUE(b.add_capability("open-door"));
    ASSERT_TRUE(a.believe_capable(b.id(), "open-door"));
    ASSERT_NE(a.desire(act.root()), kNoTerm);
    w.run(3);
    ASSERT_TRUE(has(b, I(b.id()).done(ref(b, act))));
  }
};

TEST_F(Reasons, FailureReasonIsCopiedBeforeTheCallerReusesItsBuffer) {
  std::string buf = "door handle out of reach";
  b.fail_intention(ref(b, act), buf);
  buf.assign(buf.size(), 'X');  // the caller's buffer changes before the failure goes out
  w.run(3);
  EXPECT_EQ(a.failed, 1);
  EXPECT_EQ(a.last_failure, "door handle out of reach");
}

TEST_F(Reasons, LongReasonIsCutWithAMarker) {
  const std::string longer(200, 'r');
  b.fail_intention(ref(b, act), longer);
  w.run(3);
  ASSERT_EQ(a.failed, 1);
  ASSERT_EQ(a.last_failure.size(), kReasonChars);
  EXPECT_EQ(a.last_failure.substr(0, kReasonChars - 3U), longer.substr(0, kReasonChars - 3U));
  EXPECT_EQ(a.last_failure.substr(kReasonChars - 3U), "...");
}

TEST(ReasonText, CopiesCutsAndCompares) {
  ReasonText r;
  EXPECT_TRUE(r.empty());
  std::string src = "busy";
  r.assign(src);
  src[0] = 'X';
  EXPECT_EQ(r, "busy");
  EXPECT_FALSE(r.truncated());
  r.assign(std::string(kReasonChars + 1U, 'a'));
  EXPECT_TRUE(r.truncated());
  EXPECT_EQ(r.view().size(), kReasonChars);
  r.clear();
  EXPECT_EQ(r.view(), "");
}

}  // namespace
}  // namespace marca::agents::cas::test
