// Monte Carlo localisation on a synthetic two-room map, laser simulated by ray
// casting the test grid: convergence from a wrong guess, correction of a
// biased wheel radius over a long path, bounded behaviour on bad scans.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "marca/agents/world_modeller/localiser.hpp"
#include "test_world.hpp"

namespace marca::agents::world_modeller::test {
namespace {

struct Fixture {
  TestGrid grid = two_rooms();
  std::vector<float> field = std::vector<float>(kW * kH);
  Mcl mcl;
  explicit Fixture(const MclConfig& cfg = {}) {
    EXPECT_TRUE(mcl.configure(grid.view(), field, cfg));
  }
};

TEST(Localise, ConfigureRejectsBadInput) {
  TestGrid g = two_rooms();
  std::vector<float> small(10);
  Mcl m;
  EXPECT_FALSE(m.configure(g.view(), small, {}));
  std::vector<float> field(kW * kH);
  MclConfig too_many;
  too_many.particles = kMaxParticles + 1;
  EXPECT_FALSE(m.configure(g.view(), field, too_many));
  MclConfig never_resamples;  // tempering must leave the ESS below the resampling threshold
  never_resamples.min_ess_fraction = never_resamples.resample_ess_fraction;
  EXPECT_FALSE(m.configure(g.view(), field, never_resamples));
  MclConfig no_stages;
  no_stages.wide_stages = 0;
  EXPECT_FALSE(m.configure(g.view(), field, no_stages));
  world::GridView empty;
  EXPECT_FALSE(m.configure(empty, field, {}));
  EXPECT_TRUE(m.configure(g.view(), field, {}));
  // The field is highest on walls and falls off with the distance.
  EXPECT_GT(m.field_at(0.05, 2.0), m.field_at(0.3, 2.0));
  EXPECT_GT(m.field_at(0.3, 2.0), m.field_at(2.5, 2.0));
}

TEST(Localise, ConvergesFromAWrongInitialGuess) {
  Fixture f;
  const Pose2 truth{2.6, 2.1, 0.4};
  // 0.3 m and 10 degrees off.
  f.mcl.init({truth.x_m + 0.3, truth.y_m, truth.theta_rad + 10 * kDeg}, 0.3, 0.2);
  const hal::LaserScan scan = cast(f.grid.view(), truth, 1);
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(f.mcl.correct(scan));
  const PoseEstimate e = f.mcl.estimate();
  EXPECT_LT(pos_err(e.pose, truth), 0.05) << e.pose.x_m << " " << e.pose.y_m;
  EXPECT_LT(ang_err(e.pose, truth), 2 * kDeg) << e.pose.theta_rad;
  EXPECT_EQ(e.quality, PoseQuality::kGood);
  EXPECT_GT(f.mcl.counters().resamples, 0u);
}

TEST(Localise, FieldIsSymmetricAboutWallFaces) {
  // The west wall fills x in [0, 0.10): its face is at x = 0.10, where a beam
  // stops. A point 1 cm inside the wall and one 1 cm in front of it are
  // equally likely endpoints, and so are the cells 1.5 cells either side.
  Fixture f;
  EXPECT_FLOAT_EQ(f.mcl.field_at(0.09, 2.0), f.mcl.field_at(0.11, 2.0));
  EXPECT_FLOAT_EQ(f.mcl.field_at(0.04, 2.0), f.mcl.field_at(0.16, 2.0));
  EXPECT_GT(f.mcl.field_at(0.11, 2.0), f.mcl.field_at(0.16, 2.0));
  // The 0.10 m inner wall (x 4.45 .. 4.55, cells 89 and 90): faces at 4.45 and 4.55.
  EXPECT_FLOAT_EQ(f.mcl.field_at(4.44, 1.0), f.mcl.field_at(4.46, 1.0));
  EXPECT_FLOAT_EQ(f.mcl.field_at(4.54, 1.0), f.mcl.field_at(4.56, 1.0));
}

// A chair standing still, the laser noise-free: the estimate averaged over
// the last of 60 scans (6 s) lies within 1 cm of the truth, also along the
// heading. With the centre-to-centre field it sat 2-4 cm ahead of the truth:
// every wall in the 270-degree view pulled it towards itself.
TEST(Localise, StandingChairIsLocalisedWithoutBias) {
  struct Case {
    Pose2 truth;
    double laser_x_m;
  };
  const Case cases[] = {
      {{2.6, 2.1, 0.4}, 0.45}, {{5.7, 2.2, 1.57}, 0.45}, {{1.5, 3.0, -2.0}, 0.45},
      {{3.4, 1.4, 3.0}, 0.45}, {{2.0, 2.5, -0.6}, 0.25},
  };
  for (const Case& k : cases) {
    MclConfig cfg;
    cfg.laser_x_m = k.laser_x_m;
    Fixture f(cfg);
    f.mcl.init(k.truth, 0.3, 0.2);  // the agent's default first cloud
    const hal::LaserScan scan = cast(f.grid.view(), k.truth, 1, k.laser_x_m);
    double along = 0.0;
    double across = 0.0;
    double dth = 0.0;
    int n = 0;
    for (int i = 0; i < 60; ++i) {
      f.mcl.predict(k.truth, k.truth);
      ASSERT_TRUE(f.mcl.correct(scan));
      if (i < 30) continue;
      const Pose2 e = f.mcl.estimate().pose;
      const double dx = e.x_m - k.truth.x_m;
      const double dy = e.y_m - k.truth.y_m;
      along += dx * std::cos(k.truth.theta_rad) + dy * std::sin(k.truth.theta_rad);
      across += -dx * std::sin(k.truth.theta_rad) + dy * std::cos(k.truth.theta_rad);
      dth += wrap_angle(e.theta_rad - k.truth.theta_rad);
      ++n;
    }
    along /= n;
    across /= n;
    dth /= n;
    EXPECT_LT(std::hypot(along, across), 0.01)
        << "at " << k.truth.x_m << " " << k.truth.y_m << " " << k.truth.theta_rad << ": along "
        << along << " across " << across;
    EXPECT_LT(std::fabs(dth), 0.5 * kDeg) << dth;
    EXPECT_EQ(f.mcl.estimate().quality, PoseQuality::kGood);
  }
}

// From the agent's first cloud (0.3 m, 0.2 rad around the guess) every
// estimate of the first 20 scans, standing, stays within 5 cm: the first scan
// goes in six beam subsets with resampling and roughening between them, so
// the cloud does not collapse onto the few best particles of the wide cloud
// (which left it 4-10 cm off, stuck there while the chair stood).
TEST(Localise, FirstScansAfterInitStayClose) {
  const Pose2 poses[] = {{2.6, 2.1, 0.4},  {5.7, 2.2, 1.57}, {1.5, 3.0, -2.0}, {3.4, 1.4, 3.0},
                         {2.0, 2.5, -0.6}, {6.2, 3.4, 2.5},  {0.9, 2.2, 0.0}};
  for (const Pose2& truth : poses) {
    Fixture f;
    f.mcl.init(truth, 0.3, 0.2);
    const hal::LaserScan scan = cast(f.grid.view(), truth, 1);
    double worst = 0.0;
    for (int i = 0; i < 20; ++i) {
      f.mcl.predict(truth, truth);
      ASSERT_TRUE(f.mcl.correct(scan));
      worst = std::max(worst, pos_err(f.mcl.estimate().pose, truth));
    }
    EXPECT_LT(worst, 0.05) << "at " << truth.x_m << " " << truth.y_m;
  }
}

// A cloud that has converged 8 cm off the truth must come back while the
// chair stands: the motion model adds no noise then, so only the jitter and
// the roughening on resampling move it.
TEST(Localise, ANarrowCloudOffTheTruthComesBackWhileStanding) {
  Fixture f;
  const Pose2 truth{2.6, 2.1, 0.4};
  f.mcl.init({truth.x_m + 0.08 * std::cos(0.4), truth.y_m + 0.08 * std::sin(0.4), truth.theta_rad},
             0.02, 0.01);
  const hal::LaserScan scan = cast(f.grid.view(), truth, 1);
  for (int i = 0; i < 30; ++i) {
    f.mcl.predict(truth, truth);
    ASSERT_TRUE(f.mcl.correct(scan));
  }
  EXPECT_LT(pos_err(f.mcl.estimate().pose, truth), 0.025);
}

TEST(Localise, SameSeedSameResult) {
  Fixture a;
  Fixture b;
  const Pose2 truth{2.0, 1.5, -0.5};
  const hal::LaserScan scan = cast(a.grid.view(), truth, 1);
  a.mcl.init({2.2, 1.6, -0.4}, 0.3, 0.2);
  b.mcl.init({2.2, 1.6, -0.4}, 0.3, 0.2);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(a.mcl.correct(scan));
    ASSERT_TRUE(b.mcl.correct(scan));
  }
  EXPECT_EQ(a.mcl.estimate().pose.x_m, b.mcl.estimate().pose.x_m);
  EXPECT_EQ(a.mcl.estimate().pose.theta_rad, b.mcl.estimate().pose.theta_rad);
}

TEST(Localise, CorrectsABiasedWheelRadiusOverALongPath) {
  Fixture f;
  Chair chair;
  chair.pose = {3.0, 1.2, 0.0};
  chair.r_right_m = 0.165 * 1.02;  // the right tyre is 2 % larger than configured
  DiffDriveOdometry odom(OdometryConfig{0.165, 0.56, 20.0});
  odom.reset(chair.pose);
  hal::SensorSnapshot s;
  chair.fill(s);
  (void)odom.update(s.wheels[0].position_rad, s.wheels[1].position_rad);
  f.mcl.init(chair.pose, 0.05, 0.03);
  Pose2 last = odom.pose();
  double worst_err = 0.0;
  // 0.4 m/s on a 0.8 m circle around (3, 2): about 4 laps, 100 Hz odometry, 10 Hz laser.
  for (int cycle = 0; cycle < 8000; ++cycle) {
    chair.drive(0.4, 0.5, 0.01);
    chair.fill(s);
    ASSERT_TRUE(odom.update(s.wheels[0].position_rad, s.wheels[1].position_rad));
    if (cycle % 10 == 9) {
      f.mcl.predict(last, odom.pose());
      last = odom.pose();
      ASSERT_TRUE(
          f.mcl.correct(cast(f.grid.view(), chair.pose, static_cast<std::uint32_t>(cycle))));
      if (cycle > 500) worst_err = std::max(worst_err, pos_err(f.mcl.estimate().pose, chair.pose));
    }
  }
  const PoseEstimate e = f.mcl.estimate();
  // Dead reckoning alone has drifted far; the filter has not.
  EXPECT_GT(pos_err(odom.pose(), chair.pose) + ang_err(odom.pose(), chair.pose), 0.5);
  EXPECT_LT(pos_err(e.pose, chair.pose), 0.05);
  EXPECT_LT(ang_err(e.pose, chair.pose), 2 * kDeg);
  EXPECT_LT(worst_err, 0.15);
}

TEST(Localise, BadScansAreRejectedAndCounted) {
  Fixture f;
  f.mcl.init({2.0, 2.0, 0.0}, 0.1, 0.1);
  hal::LaserScan none;
  EXPECT_FALSE(f.mcl.correct(none));
  hal::LaserScan blind = cast(f.grid.view(), {2.0, 2.0, 0.0}, 1);
  for (std::size_t k = 0; k < blind.beam_count; ++k) blind.ranges_m[k] = 8.0f;  // no returns
  EXPECT_FALSE(f.mcl.correct(blind));
  hal::LaserScan nan = cast(f.grid.view(), {2.0, 2.0, 0.0}, 2);
  nan.angle_increment_rad = std::nanf("");
  EXPECT_FALSE(f.mcl.correct(nan));
  EXPECT_EQ(f.mcl.counters().scans_rejected, 3u);
  EXPECT_EQ(f.mcl.counters().corrections, 0u);
  EXPECT_EQ(f.mcl.estimate().quality, PoseQuality::kNotLocalised);
}

}  // namespace
}  // namespace marca::agents::world_modeller::test
