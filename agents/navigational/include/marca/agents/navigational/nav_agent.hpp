// Navigational Agent on the Common Agent Structure: three skill units
// (reactive VFH+, deliberative pure pursuit with local detours, human guidance
// with the joystick) chosen by the Smart Selector from the five state factors.
// cycle() is the real-time entry: inputs in, CAS step, (v, omega) out; the
// Sentry still filters that command before the drive. docs/navigation.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "marca/acl/text.hpp"
#include "marca/agents/cas/agent.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/agents/navigational/factors.hpp"
#include "marca/agents/navigational/local_planner.hpp"
#include "marca/agents/navigational/pure_pursuit.hpp"
#include "marca/agents/navigational/vfh.hpp"
#include "marca/hal/can_frame.hpp"
#include "marca/hal/hmi/hmi.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::navigational {

inline constexpr std::size_t kHmiOutbox = 4;
inline constexpr std::size_t kPlaceLabels = 32;

struct NavTwist {
  double v_mps{0.0};
  double omega_rad_s{0.0};
};

struct NavConfig {
  double goal_tolerance_m{0.15};
  // Reactive unit: fails after this long without any free direction.
  std::int64_t reactive_blocked_ms{10'000};
  // Deliberative unit: the path counts as blocked when the corridor toward the
  // lookahead point has a return closer than this; the detour (VFH+ toward the
  // lookahead point) ends after `rejoin_clear_steps` clear steps and fails
  // after `detour_max_ms`.
  double path_blocked_m{1.0};
  // Reactive unit: a carrot more than this off the heading is turned to on the spot.
  double reactive_turn_rad{1.2};
  double reactive_turn_rad_s{0.6};
  // ... and, turning at a corner of the route (the carrot waited there), it
  // turns on until the carrot is within this of the heading: a chair that
  // drives off half-turned in a 1.8 m corridor brings its footrests to the
  // wall and cannot turn there.
  double reactive_turn_done_rad{0.35};
  // Reactive unit: its carrot stops at the route's sharp corners (a doorway's
  // square-on approach, a corridor junction) as pursuit's lookahead does, and
  // the chair slows to arrive at them with pursuit's own law and numbers
  // (PursuitConfig::arrive_decel_mps2, v_min_mps): v <= max(sqrt(2 a d), v_min).
  // A 1.1 m chair with its axle 0.30 m from the rear turns on the spot only
  // near a corridor's middle, where the route's corners are.
  // Reactive unit, a stop point in sight (the corner its carrot waits at, or
  // the goal): within `goal_in_sight_m`, if the chair-wide corridor toward it
  // is free for `goal_in_sight_clear_m` beyond it (the footrests are 0.80 m
  // ahead of the axle), it drives straight at it, at most
  // `goal_in_sight_v_mps`. VFH+ marks every direction toward a wall nearer
  // than 1.4 m as blocked, so without this it reaches neither a corridor's
  // middle from a door nor a goal by a wall.
  // The axle stops short of it by the corner's reach (0.25 m, pursuit's) or
  // the goal tolerance, so that much less is needed.
  double goal_in_sight_m{1.5};
  double goal_in_sight_clear_m{0.90};
  double goal_in_sight_v_mps{0.50};
  // Reactive unit, leaving a narrow passage (VFH+'s narrow-passage fallback
  // chose): the chair holds its heading and drives on slowly until it is this
  // far past the last narrow step, while the chair-wide corridor ahead is free
  // for `doorway_exit_free_m` from the axle (the footrests are 0.80 m ahead of
  // it). The rear half of the chair, which the laser cannot see, is then out
  // of the door frame before it turns.
  double doorway_exit_m{0.75};
  double doorway_exit_free_m{1.10};
  double doorway_exit_v_mps{0.35};
  // Reactive unit, a command the chair does not follow (the Sentry refuses a
  // turn that would swing the unseen rear into a frame, or holds it short of
  // a wall): after this long without moving 2 cm or 0.03 rad it straightens
  // out as from a narrow passage (ahead, holding its heading, while the way
  // ahead is free); a refused straightening or doorway exit gives the turn
  // another go. 0: off.
  std::int64_t reactive_refused_ms{1'500};
  std::size_t rejoin_clear_steps{5};
  std::int64_t detour_max_ms{20'000};
  // The go-to step fails ("navigation: no progress") after this long without
  // the local-minimum factor's progress (0.2 m along the route), whichever
  // units drove meanwhile: a reselection restarts a unit's own give-up
  // clock, so without it a chair switching units in front of a person who
  // waits for it would dither until the mission's time runs out. 0: off.
  std::int64_t stall_fail_ms{25'000};
  // Something the map does not have in the way (a person standing in a
  // corridor, a cart left in a doorway): once a robotic unit has stood
  // `excuse_after_ms` with it within `excuse_distance_m` toward its target,
  // the chair says "excuse me" (HMI info hal::hmi::kInfoExcuseMe) and waits up
  // to `excuse_wait_ms` for the way to clear, its units' give-up clocks held.
  // Still blocked, it offers the occupant the wheel (the human unit guides
  // the go-to); without that the go-to fails "blocked by something not in the
  // map at (x, y)", and the Planner's replan goes round that spot.
  // The local planner (local_planner.hpp) when the way along the route is
  // blocked by what the map does not have: a path round it where the
  // footprint fits, replanned every `local_replan_ms` from the current scan,
  // followed at `local_v_max_mps` at most.
  std::int64_t local_replan_ms{500};
  double local_v_max_mps{0.35};
  std::int64_t excuse_after_ms{1'500};
  double excuse_distance_m{1.6};
  std::int64_t excuse_wait_ms{8'000};
  bool offer_human_when_blocked{true};
  // Human unit: joystick -> (v, omega) scaling, and the prompt's timeout.
  double human_v_max_mps{0.8};
  double human_omega_max_rad_s{1.0};
  std::uint8_t prompt_timeout_s{0};
  std::int64_t reselect_period_ms{500};
  double wheel_radius_m{0.165};
  // What the Smart Selector is given as a period's reward: the full reward,
  // or its cost-to-go form (every term but progress; whoever ends a run pays
  // its unfinished route through the learner's end_episode). total_reward()
  // is the full reward either way (docs/learning.md).
  learning::NavLearnerReward learner_reward{learning::NavLearnerReward::kFull};
};

// What the units share: this cycle's inputs and the command they produce.
struct NavShared {
  NavConfig cfg{};
  const hal::SensorSnapshot* snapshot{nullptr};
  Pose2 pose{};
  double speed_mps{0.0};
  std::int64_t now_ms{0};
  NavTwist out{};
  bool goal_set{false};
  // `goal` is the running go-to's: a robotic unit of this request set it (a
  // person guiding to a place's words alone has none; the stall clock needs one).
  bool goal_is_current{false};
  Point2 goal{};
  Point2 target{};  // what the factors look toward
  std::array<Point2, kMaxWaypoints> planned{};
  std::size_t planned_count{0};
  Point2 planned_for{};  // the go-to pose the planned path serves (its end may be a transit point)
  std::size_t route_segment{0};  // progress along the planned path: the segment the chair is on
  // The local planner's window and its current path (NavConfig::local_*).
  const world::GridView* map{nullptr};
  LocalPlanner local{};
  LocalPath local_path{};
  PurePursuit local_pursuit{};
  bool local_active{false};
  std::int64_t local_planned_ms{0};
  std::int64_t local_failed_ms{-1};  // the last search that found no way (-1: none)
  std::uint32_t local_paths{0};  // local paths followed
  // Set while the person holds the wheel offered because the way was blocked:
  // their "unable" fails the go-to with this (the spot, for the Planner).
  std::string_view blocked_reason{};
  std::string_view fail_reason{};  // set by a unit that gave up (static text)
  NavFactors factors{};
  // Prompts to the person (CAN frames for node 5), drained by the HAL side.
  std::array<hal::CanFrame, kHmiOutbox> outbox{};
  std::size_t out_head{0};
  std::size_t out_count{0};
  std::uint32_t outbox_full{0};
  bool push_frame(const hal::CanFrame& f) noexcept;
};

class ReactiveUnit final : public cas::SkillUnit {
 public:
  explicit ReactiveUnit(NavShared& sh) noexcept : sh_(sh) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "reactive"; }
  [[nodiscard]] cas::SkillKind kind() const noexcept override { return cas::SkillKind::kRobotic; }
  [[nodiscard]] bool handles(cas::ActionKind a) const noexcept override;
  [[nodiscard]] bool start(const cas::SkillParams& p, std::int64_t now_ms) noexcept override;
  [[nodiscard]] cas::SkillStatus step(std::int64_t now_ms) noexcept override;
  void cancel() noexcept override { running_ = false; }
  [[nodiscard]] VfhPlus& vfh() noexcept { return vfh_; }
  [[nodiscard]] bool leaving_narrow() const noexcept { return straight_ == Straight::kDoorway; }
  // Times it straightened out after a refused command (docs/navigation.md).
  [[nodiscard]] std::uint32_t straightenings() const noexcept { return straightenings_; }

 private:
  // Straight on, holding a heading: out of a narrow passage (a narrow VFH+
  // step re-arms it), or out of a command the chair did not follow (ahead of
  // everything else).
  enum class Straight : std::uint8_t { kNo, kDoorway, kHeld };
  [[nodiscard]] cas::SkillStatus drive(std::int64_t now_ms) noexcept;
  void go_straight(Straight why) noexcept;
  [[nodiscard]] NavTwist hold_heading() const noexcept;
  // Speed to arrive at a point `d_m` ahead without overshoot (pursuit's law).
  [[nodiscard]] double arrive_speed(double d_m) const noexcept;
  NavShared& sh_;
  VfhPlus vfh_{};
  PurePursuit carrot_{};  // only its lookahead point: where along the route to head
  bool running_{false};
  std::int64_t last_free_ms_{0};
  bool turning_{false};         // turning on the spot toward the carrot
  bool full_turn_{false};       // ... after a corner: to within reactive_turn_done_rad
  bool carrot_at_corner_{false};
  Straight straight_{Straight::kNo};
  Point2 straight_from_{};      // where it began (the last narrow step, or the held command)
  double straight_heading_rad_{0.0};
  bool commanded_{false};       // the last command asked for motion
  Pose2 still_pose_{};          // where the chair stood since still_since_ms_
  std::int64_t still_since_ms_{0};
  std::uint32_t straightenings_{0};
};

class DeliberativeUnit final : public cas::SkillUnit {
 public:
  explicit DeliberativeUnit(NavShared& sh) noexcept : sh_(sh) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "deliberative"; }
  [[nodiscard]] cas::SkillKind kind() const noexcept override { return cas::SkillKind::kRobotic; }
  [[nodiscard]] bool handles(cas::ActionKind a) const noexcept override;
  [[nodiscard]] bool start(const cas::SkillParams& p, std::int64_t now_ms) noexcept override;
  [[nodiscard]] cas::SkillStatus step(std::int64_t now_ms) noexcept override;
  void cancel() noexcept override { running_ = false; }
  [[nodiscard]] bool detouring() const noexcept { return detour_; }
  [[nodiscard]] std::uint32_t detours() const noexcept { return detours_; }
  [[nodiscard]] PurePursuit& tracker() noexcept { return pursuit_; }

 private:
  NavShared& sh_;
  PurePursuit pursuit_{};
  VfhPlus vfh_{};
  bool running_{false};
  bool detour_{false};
  std::size_t clear_steps_{0};
  std::int64_t detour_since_ms_{0};
  std::uint32_t detours_{0};
};

class HumanUnit final : public cas::SkillUnit {
 public:
  explicit HumanUnit(NavShared& sh) noexcept : sh_(sh) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "human"; }
  [[nodiscard]] cas::SkillKind kind() const noexcept override { return cas::SkillKind::kHuman; }
  [[nodiscard]] bool handles(cas::ActionKind a) const noexcept override;
  [[nodiscard]] bool start(const cas::SkillParams& p, std::int64_t now_ms) noexcept override;
  [[nodiscard]] cas::SkillStatus step(std::int64_t now_ms) noexcept override;
  void cancel() noexcept override;

  // The places file's index of a label (the prompt carries the index).
  [[nodiscard]] bool add_place(std::string_view label, std::uint16_t index) noexcept;
  void on_reply(const hal::hmi::Reply& r) noexcept;
  [[nodiscard]] std::uint32_t interventions() const noexcept { return interventions_; }
  [[nodiscard]] std::uint16_t prompt_seq() const noexcept { return seq_; }
  // An info prompt outside any guidance ("excuse me"): its ack is not awaited.
  void say(std::uint16_t message) noexcept { send(hal::hmi::PromptKind::kInfo, message); }

 private:
  void send(hal::hmi::PromptKind kind, std::uint16_t param) noexcept;
  struct Place {
    acl::BoundedText<cas::kLabelCapacity> label;
    std::uint16_t index{0};
  };
  NavShared& sh_;
  std::array<Place, kPlaceLabels> places_{};
  std::size_t place_count_{0};
  bool running_{false};
  bool person_done_{false};
  bool person_unable_{false};
  std::uint16_t seq_{0};
  std::uint16_t active_seq_{0};
  std::uint32_t interventions_{0};
};

// (stop): the Plan Sequencer's request when a Sentry alert blocks the chair.
// Commands zero and is done once the chair stands (|v| below 0.05 m/s).
class StopUnit final : public cas::SkillUnit {
 public:
  explicit StopUnit(NavShared& sh) noexcept : sh_(sh) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "stop"; }
  [[nodiscard]] cas::SkillKind kind() const noexcept override { return cas::SkillKind::kRobotic; }
  [[nodiscard]] bool handles(cas::ActionKind a) const noexcept override { return a == cas::ActionKind::kStop; }
  [[nodiscard]] bool start(const cas::SkillParams& p, std::int64_t now_ms) noexcept override;
  [[nodiscard]] cas::SkillStatus step(std::int64_t now_ms) noexcept override;
  void cancel() noexcept override { running_ = false; }

 private:
  NavShared& sh_;
  bool running_{false};
};

class NavigationalAgent final : public cas::CasAgent {
 public:
  // `world`: the World Modeller, asked for poses and labels.
  NavigationalAgent(cas::MessagePort& port, acl::AgentId me, acl::AgentId world,
                    const NavConfig& cfg = {}) noexcept;

  // One cycle: this cycle's inputs, the CAS step (messages, selection, the
  // active unit), then the command. `now_ms` is UTC ms, as CasAgent::step wants.
  // `person_alerts`: the Sentry's count of alerts raised by the person.
  // Call this instead of CasAgent::step/step_task: the units need the inputs.
  NavTwist cycle(const hal::SensorSnapshot& s, const Pose2& pose, std::uint32_t person_alerts,
                 std::int64_t now_ms) noexcept;
  [[nodiscard]] NavTwist command() const noexcept { return sh_.out; }

  // A planned path for the next go-to (the Planner/World Modeller supplies it;
  // without one the deliberative unit drives the straight line to the goal).
  [[nodiscard]] bool set_planned_path(std::span<const Point2> waypoints) noexcept;
  // A path planned for the go-to whose (World Modeller) pose is `for_goal`; a
  // go-to of that pose then drives to the path's end, which for a corridor
  // passed on the way is the point abreast of the next door (Planner).
  [[nodiscard]] bool set_planned_path(std::span<const Point2> waypoints, const Point2& for_goal) noexcept;
  void configure_factors(const FactorConfig& f) noexcept {
    sh_.factors.configure(f);
    sh_.map = f.map;
    LocalPlannerConfig lc = sh_.local.config();
    lc.laser_x_m = f.laser_x_m;
    sh_.local.configure(lc);
  }
  // The chair's outline for the local planner (the Sentry's, the Planner's).
  void set_footprint(double front_m, double rear_m, double half_width_m) noexcept {
    LocalPlannerConfig lc = sh_.local.config();
    lc.costmap.footprint = {front_m, rear_m, half_width_m};
    sh_.local.configure(lc);
  }
  [[nodiscard]] std::uint32_t local_paths() const noexcept { return sh_.local_paths; }
  [[nodiscard]] bool add_place(std::string_view label, std::uint16_t index) noexcept {
    return human_.add_place(label, index);
  }
  void on_hmi_reply(const hal::hmi::Reply& r) noexcept { human_.on_reply(r); }
  [[nodiscard]] bool pop_hmi_frame(hal::CanFrame& out) noexcept;

  [[nodiscard]] const FactorValues& factors() const noexcept { return sh_.factors.values(); }
  [[nodiscard]] ReactiveUnit& reactive() noexcept { return reactive_; }
  [[nodiscard]] DeliberativeUnit& deliberative() noexcept { return deliberative_; }
  [[nodiscard]] HumanUnit& human() noexcept { return human_; }
  [[nodiscard]] const NavShared& shared() const noexcept { return sh_; }
  // The Sentry's reflex stopped the chair last cycle (a safety term of the reward).
  void note_sentry_stop(bool stopped) noexcept { sentry_stop_ = stopped; }
  // Sum of the reward (docs/learning.md) over every decision period so far.
  [[nodiscard]] double total_reward() const noexcept { return total_reward_; }
  // Sum of what the Smart Selector was given (NavConfig::learner_reward).
  [[nodiscard]] double learner_reward_sum() const noexcept { return learner_reward_sum_; }
  // Go-to steps failed by NavConfig::stall_fail_ms.
  [[nodiscard]] std::uint32_t stalls() const noexcept { return stalls_; }
  // "Excuse me" said; the wheel offered to the occupant after it; ways that cleared.
  [[nodiscard]] std::uint32_t excuses() const noexcept { return excuses_; }
  [[nodiscard]] std::uint32_t human_offers() const noexcept { return human_offers_; }
  [[nodiscard]] std::uint32_t ways_cleared() const noexcept { return ways_cleared_; }

 protected:
  [[nodiscard]] double step_reward() noexcept override;
  [[nodiscard]] double skill_reward(bool done) noexcept override;
  [[nodiscard]] cas::SelectorState selector_state() noexcept override { return sh_.factors.values().state(); }
  [[nodiscard]] bool feasible(acl::TermView) noexcept override;

 private:
  NavShared sh_{};
  ReactiveUnit reactive_{sh_};
  DeliberativeUnit deliberative_{sh_};
  HumanUnit human_{sh_};
  StopUnit stop_{sh_};
  [[nodiscard]] double take_reward(bool arrived, bool failed) noexcept;
  learning::NavRewardAccumulator reward_{};
  double total_reward_{0.0};
  double learner_reward_sum_{0.0};
  double last_goal_distance_m_{-1.0};
  std::int64_t last_cycle_ms_{0};
  bool sentry_stop_{false};
  bool last_sentry_stop_{false};  // the reward pays a stop at its onset
  bool was_navigating_{false};    // last cycle ran a go-to unit (the stall clock's start)
  std::uint32_t stalls_{0};
  // Blocked by something the map does not have (NavConfig::excuse_*).
  enum class Excuse : std::uint8_t { kNone, kWaiting, kOffered };
  void watch_the_way(std::int64_t now_ms) noexcept;
  Excuse excuse_{Excuse::kNone};
  static constexpr std::uint32_t kMaxExcuses = 2;  // per go-to; then the wheel is offered at once
  std::uint32_t excuses_this_go_to_{0};
  std::int64_t blocked_since_ms_{-1};
  std::int64_t excused_at_ms_{0};
  cas::TermRef excuse_action_{cas::kNoTerm};
  Point2 blocked_at_{};
  acl::BoundedText<96> blocked_text_{};
  std::uint32_t excuses_{0};
  std::uint32_t human_offers_{0};
  std::uint32_t ways_cleared_{0};
  cas::RuleSelector selector_{cas::SelectorRule{&cas::intuitive_navigation_rule}};
};

}  // namespace marca::agents::navigational
