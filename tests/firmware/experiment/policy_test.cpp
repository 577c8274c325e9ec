// The experiment's policies (firmware/experiment/src/policy.cpp): the rule
// and its "rule-reactive" diagnostic choose the units they say they choose,
// and an unknown name is an error listing the known ones.
#include "marca/experiment/policy.hpp"

#include <gtest/gtest.h>

#include <string>

#include "../../agents/learning/fixtures.hpp"
#include "marca/agents/cas/selector.hpp"
#include "marca/experiment/config.hpp"

namespace marca::experiment {
namespace {

namespace cas = agents::cas;

cas::SelectorState state(bool obstacle, bool local_min, bool critical, std::uint8_t re) {
  cas::SelectorState s;
  s.count = 5;
  s.features[cas::kFeatureObstacle] = obstacle ? 1 : 0;
  s.features[cas::kFeatureLocalMinimum] = local_min ? 1 : 0;
  s.features[cas::kFeatureCriticalObstacle] = critical ? 1 : 0;
  s.features[cas::kFeatureRobotEnergy] = re;
  s.features[cas::kFeatureHumanEnergy] = 2;
  return s;
}

struct Units {
  agents::learning::test::NamedUnit human{"human", cas::SkillKind::kHuman};
  agents::learning::test::NamedUnit delib{"deliberative"};
  agents::learning::test::NamedUnit react{"reactive"};
  std::array<cas::SkillUnit*, cas::kSkillUnits> all{&react, &delib, &human, nullptr};
  std::array<bool, cas::kSkillUnits> eligible{true, true, true, false};
};

std::string_view choose(Policy& p, Units& u, const cas::SelectorState& s) {
  const cas::UnitChoice c = p.selector().select(s, cas::ActionKind::kGoTo, u.all, u.eligible);
  return c.unit < u.all.size() && u.all[c.unit] != nullptr ? u.all[c.unit]->name() : "none";
}

TEST(ExperimentPolicy, RuleReactiveIsTheRuleWithReactiveForAClearWay) {
  std::string err;
  auto rule = make_policy("intuitive", 1, err);
  auto diag = make_policy("rule-reactive", 1, err);
  ASSERT_TRUE(rule && diag) << err;
  EXPECT_FALSE(diag->learns());
  Units u;
  for (const std::uint8_t re : {std::uint8_t{0}, std::uint8_t{2}}) {
    // A clear way: the rule plans, the diagnostic drives reactively.
    EXPECT_EQ(choose(*rule, u, state(false, false, false, re)), "deliberative");
    EXPECT_EQ(choose(*diag, u, state(false, false, false, re)), "reactive");
    // Everything else as the rule.
    EXPECT_EQ(choose(*diag, u, state(false, false, true, re)), "human");
    EXPECT_EQ(choose(*diag, u, state(true, false, false, re)), "reactive");
    EXPECT_EQ(choose(*diag, u, state(false, true, false, re)), "reactive");
  }
  // Reactive not eligible: the rule's choice stands.
  u.eligible = {false, true, true, false};
  EXPECT_EQ(choose(*diag, u, state(false, false, false, 2)), "deliberative");
}

TEST(ExperimentPolicy, UnknownNamesListTheKnownOnes) {
  std::string err;
  EXPECT_EQ(make_policy("magic", 1, err), nullptr);
  EXPECT_NE(err.find("unknown policy \"magic\""), std::string::npos) << err;
  EXPECT_NE(err.find(known_policies_text()), std::string::npos) << err;
  EXPECT_NE(known_policies_text().find("rule-reactive"), std::string::npos);
  for (const std::string_view n : kPolicyNames) {
    EXPECT_TRUE(known_policy(n));
    EXPECT_NE(make_policy(n, 3, err), nullptr) << n << ": " << err;
  }
}

}  // namespace
}  // namespace marca::experiment
