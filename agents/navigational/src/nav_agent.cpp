// The Navigational Agent's skill units and its cycle.
#include "marca/agents/navigational/nav_agent.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace marca::agents::navigational {

using cas::ActionKind;
using cas::SkillStatus;

bool NavShared::push_frame(const hal::CanFrame& f) noexcept {
  if (out_count == kHmiOutbox) {
    ++outbox_full;
    return false;
  }
  outbox[(out_head + out_count) % kHmiOutbox] = f;
  ++out_count;
  return true;
}

namespace {
bool is_navigation(ActionKind a) noexcept { return a == ActionKind::kGoTo || a == ActionKind::kFollowPath; }

double distance_to_goal(const NavShared& sh) noexcept {
  return std::hypot(sh.goal.x_m - sh.pose.x_m, sh.goal.y_m - sh.pose.y_m);
}

// The planned path serves this go-to: it was planned for the go-to's pose.
bool path_serves(const NavShared& sh, const cas::SkillParams& p) noexcept {
  return sh.planned_count > 0 &&
         std::hypot(sh.planned_for.x_m - p.x_m, sh.planned_for.y_m - p.y_m) <= sh.cfg.goal_tolerance_m;
}

// The go-to's goal: the end of the path planned for it (a transit point when
// the place is a corridor passed on the way), else the place's pose.
void set_goal(NavShared& sh, const cas::SkillParams& p, std::int64_t now_ms) noexcept {
  const Point2 g = path_serves(sh, p) ? sh.planned[sh.planned_count - 1] : Point2{p.x_m, p.y_m};
  if (!sh.goal_set || g.x_m != sh.goal.x_m || g.y_m != sh.goal.y_m) {
    sh.factors.new_goal(g, now_ms);
    sh.route_segment = 0;
  }
  sh.goal = g;
  sh.goal_set = true;
  sh.goal_is_current = true;
  sh.target = g;
}

// The local planner's path round what blocks the route, (re)planned every
// local_replan_ms; false when there is none (the unit goes its own way).
bool follow_local(NavShared& sh, std::int64_t now_ms, NavTwist& out) noexcept {
  if (sh.snapshot == nullptr || sh.snapshot->laser.beam_count == 0) return false;
  // A search that found nothing is not repeated before local_replan_ms
  // either: at most one window and search per period on the loop.
  if (!sh.local_active && sh.local_failed_ms >= 0 && now_ms - sh.local_failed_ms < sh.cfg.local_replan_ms) return false;
  if (!sh.local_active || now_ms - sh.local_planned_ms >= sh.cfg.local_replan_ms) {
    const std::array<Point2, 2> line{Point2{sh.pose.x_m, sh.pose.y_m}, sh.goal};
    const bool routed = sh.planned_count >= 2 &&
                        std::hypot(sh.planned[sh.planned_count - 1].x_m - sh.goal.x_m,
                                   sh.planned[sh.planned_count - 1].y_m - sh.goal.y_m) < 1e-6;
    const Point2* route = routed ? sh.planned.data() : line.data();
    const std::size_t n = routed ? sh.planned_count : line.size();
    sh.local_planned_ms = now_ms;
    if (!sh.local_active) sh.local_path = LocalPath{};  // a fresh detour: no path to keep
    bool replanned = true;
    if (sh.local.plan(sh.map, sh.snapshot->laser, sh.pose, route, n, sh.local_path, &replanned) !=
            planner::GridStatus::kOk ||
        sh.local_path.count < 2) {
      sh.local_active = false;
      sh.local_failed_ms = now_ms;
      return false;
    }
    sh.local_failed_ms = -1;
    if (sh.local_active && !replanned) {  // the same path, still clear: on along it
      const PursuitOutput po = sh.local_pursuit.step(sh.pose, sh.speed_mps);
      if (po.done) {
        sh.local_active = false;
        return false;
      }
      sh.target = po.lookahead;
      out = NavTwist{po.v_mps, po.omega_rad_s};
      return true;
    }
    if (!sh.local_active) ++sh.local_paths;
    PursuitConfig pc = sh.local_pursuit.config();
    pc.v_max_mps = sh.cfg.local_v_max_mps;
    pc.goal_tolerance_m = 0.25;
    sh.local_pursuit.configure(pc);
    if (!sh.local_pursuit.set_path(std::span<const Point2>(sh.local_path.points.data(), sh.local_path.count))) {
      sh.local_active = false;
      return false;
    }
    sh.local_pursuit.rejoin(Point2{sh.pose.x_m, sh.pose.y_m});
    sh.local_active = true;
  }
  const PursuitOutput po = sh.local_pursuit.step(sh.pose, sh.speed_mps);
  if (po.done) {
    sh.local_active = false;  // round it: back on the route
    return false;
  }
  sh.target = po.lookahead;
  out = NavTwist{po.v_mps, po.omega_rad_s};
  return true;
}

// What is left of the way to the goal: along the planned path when the units
// follow it (the chair's projection on the nearest of the next few segments,
// never going back), else the straight line.
double remaining_m(NavShared& sh) noexcept {
  const double straight = distance_to_goal(sh);
  const std::size_t n = sh.planned_count;
  if (n < 2) return straight;
  const Point2& end = sh.planned[n - 1];
  if (std::hypot(end.x_m - sh.goal.x_m, end.y_m - sh.goal.y_m) > 1e-6) return straight;
  constexpr std::size_t kWindow = 6;
  double best = 1e18;
  std::size_t seg = sh.route_segment;
  Point2 at{};
  for (std::size_t i = sh.route_segment; i + 1 < n && i < sh.route_segment + kWindow; ++i) {
    const Point2& a = sh.planned[i];
    const Point2& b = sh.planned[i + 1];
    const double dx = b.x_m - a.x_m;
    const double dy = b.y_m - a.y_m;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0.0 ? ((sh.pose.x_m - a.x_m) * dx + (sh.pose.y_m - a.y_m) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const Point2 q{a.x_m + t * dx, a.y_m + t * dy};
    const double d = std::hypot(sh.pose.x_m - q.x_m, sh.pose.y_m - q.y_m);
    if (d < best) {
      best = d;
      seg = i;
      at = q;
    }
  }
  if (best >= 1e18) return straight;
  sh.route_segment = seg;
  double rest = std::hypot(sh.planned[seg + 1].x_m - at.x_m, sh.planned[seg + 1].y_m - at.y_m);
  for (std::size_t i = seg + 1; i + 1 < n; ++i) {
    rest += std::hypot(sh.planned[i + 1].x_m - sh.planned[i].x_m, sh.planned[i + 1].y_m - sh.planned[i].y_m);
  }
  return best + rest;
}

double goal_direction(const NavShared& sh, const Point2& target) noexcept {
  const Point2 c = to_chair(sh.pose, target);
  return std::atan2(c.y_m, c.x_m);
}
}  // namespace

// ---- reactive: VFH+ toward the route's carrot (the goal without a route) ----

namespace {
// The planned path if it ends at the goal, else the straight line to it.
bool load_path(NavShared& sh, PurePursuit& pursuit, const cas::SkillParams& p) noexcept {
  bool ok = false;
  if (path_serves(sh, p)) ok = pursuit.set_path(std::span<const Point2>(sh.planned.data(), sh.planned_count));
  if (!ok) {
    const std::array<Point2, 2> line{Point2{sh.pose.x_m, sh.pose.y_m}, sh.goal};
    ok = pursuit.set_path(line);
  }
  PursuitConfig pc = pursuit.config();
  pc.goal_tolerance_m = sh.cfg.goal_tolerance_m;
  pursuit.configure(pc);
  pursuit.rejoin(Point2{sh.pose.x_m, sh.pose.y_m});
  return ok;
}
}  // namespace

bool ReactiveUnit::handles(ActionKind a) const noexcept { return is_navigation(a); }

bool ReactiveUnit::start(const cas::SkillParams& p, std::int64_t now_ms) noexcept {
  if (!p.has_pose) return false;
  set_goal(sh_, p, now_ms);
  vfh_.reset();
  straight_ = Straight::kNo;
  turning_ = false;
  full_turn_ = false;
  carrot_at_corner_ = false;
  commanded_ = false;
  still_pose_ = sh_.pose;
  still_since_ms_ = now_ms;
  running_ = load_path(sh_, carrot_, p);
  sh_.local_active = false;
  // Only the carrot's position matters here (and the corner it stops at):
  // pursuit's own command is not used. It is always the far lookahead: VFH+
  // steers by its direction, and a near carrot swings aside while VFH+ goes
  // round an obstacle, so the chair would turn back to face it.
  PursuitConfig cc = carrot_.config();
  cc.turn_in_place_rad = 10.0;
  cc.lookahead_min_m = cc.lookahead_max_m;
  carrot_.configure(cc);
  last_free_ms_ = now_ms;
  return running_;
}

SkillStatus ReactiveUnit::step(std::int64_t now_ms) noexcept {
  const SkillStatus st = drive(now_ms);
  commanded_ = running_ && (std::fabs(sh_.out.v_mps) > 0.01 || std::fabs(sh_.out.omega_rad_s) > 0.01);
  return st;
}

void ReactiveUnit::go_straight(Straight why) noexcept {
  straight_ = why;
  straight_from_ = Point2{sh_.pose.x_m, sh_.pose.y_m};
  straight_heading_rad_ = sh_.pose.theta_rad;
}

NavTwist ReactiveUnit::hold_heading() const noexcept {
  const double err = wrap_pi(straight_heading_rad_ - sh_.pose.theta_rad);
  return NavTwist{sh_.cfg.doorway_exit_v_mps, std::clamp(err, -0.15, 0.15)};
}

double ReactiveUnit::arrive_speed(double d_m) const noexcept {
  const PursuitConfig& pc = carrot_.config();
  return std::max(std::sqrt(2.0 * pc.arrive_decel_mps2 * d_m), pc.v_min_mps);
}

SkillStatus ReactiveUnit::drive(std::int64_t now_ms) noexcept {
  if (!running_) return SkillStatus::kRunning;
  if (distance_to_goal(sh_) <= sh_.cfg.goal_tolerance_m) {
    running_ = false;
    return SkillStatus::kDone;
  }
  // The carrot moves along the route with the chair; VFH+ picks the free
  // direction nearest to it (no path tracking: that is the deliberative unit).
  carrot_.rejoin(Point2{sh_.pose.x_m, sh_.pose.y_m});
  const PursuitOutput po = carrot_.step(sh_.pose, sh_.speed_mps);
  sh_.target = po.done ? sh_.goal : po.lookahead;
  const bool at_corner = carrot_at_corner_;  // the carrot waited at a corner last step
  carrot_at_corner_ = po.corner_m >= 0.0;
  if (sh_.snapshot == nullptr) return SkillStatus::kRunning;
  const Point2 tgt_c = to_chair(sh_.pose, sh_.target);
  const double to_target = std::atan2(tgt_c.y_m, tgt_c.x_m);
  // A command the chair has not followed for `reactive_refused_ms`: try
  // the other way out. Turning or arcing -> straighten out (ahead, holding
  // the heading); straightening or a doorway exit refused too -> back to
  // turning toward the carrot. Bounded by the go-to's stall clock.
  const bool moved = std::hypot(sh_.pose.x_m - still_pose_.x_m, sh_.pose.y_m - still_pose_.y_m) > 0.02 ||
                     std::fabs(wrap_pi(sh_.pose.theta_rad - still_pose_.theta_rad)) > 0.03;
  if (moved || !commanded_) {
    still_pose_ = sh_.pose;
    still_since_ms_ = now_ms;
  } else if (sh_.cfg.reactive_refused_ms > 0 && now_ms - still_since_ms_ > sh_.cfg.reactive_refused_ms) {
    still_since_ms_ = now_ms;
    NavTwist local{};
    // Held beside something the map does not have (a person, a cart): first
    // the local planner's way round it.
    const bool unmapped_near = sh_.snapshot != nullptr &&
                               sh_.factors.unexpected_distance_m(sh_.snapshot->laser, sh_.pose, 0.0) <
                                   sh_.cfg.excuse_distance_m;
    if (unmapped_near && !sh_.local_active && follow_local(sh_, now_ms, local)) {
      // Held where it stands (the Sentry refuses the way VFH+ picked): the
      // local planner's path round whatever is there, where the footprint fits.
      straight_ = Straight::kNo;
      turning_ = false;
      last_free_ms_ = now_ms;
      sh_.out = local;
      return SkillStatus::kRunning;
    }
    if (straight_ != Straight::kNo) {
      straight_ = Straight::kNo;
    } else {
      go_straight(Straight::kHeld);
      ++straightenings_;
    }
  }
  // Out of a narrow passage (or straightening out): straight on, holding the
  // heading, until the rear half is clear of the frame or the way ahead closes.
  if (straight_ != Straight::kNo &&
      (std::hypot(sh_.pose.x_m - straight_from_.x_m, sh_.pose.y_m - straight_from_.y_m) >=
           sh_.cfg.doorway_exit_m ||
       sh_.factors.corridor_distance_m(sh_.snapshot->laser, 0.0) <= sh_.cfg.doorway_exit_free_m)) {
    straight_ = Straight::kNo;
  }
  if (straight_ == Straight::kHeld) {
    last_free_ms_ = now_ms;
    turning_ = false;
    sh_.out = hold_heading();
    return SkillStatus::kRunning;
  }
  const bool exiting = straight_ == Straight::kDoorway;
  // At a corner the carrot waited at, the turn goes on to within
  // reactive_turn_done_rad; elsewhere (the carrot swung aside while VFH+
  // steers round an obstacle) it ends at reactive_turn_rad, or the two would
  // take turns facing the obstacle and the carrot.
  if (exiting) {
    turning_ = false;
  } else if (std::fabs(to_target) > sh_.cfg.reactive_turn_rad) {
    if (!turning_) full_turn_ = at_corner;
    turning_ = true;
  } else if (!full_turn_ || std::fabs(to_target) < sh_.cfg.reactive_turn_done_rad) {
    turning_ = false;
  }
  if (turning_) {
    // The carrot is beside or behind: turn on the spot toward it first. VFH+
    // only sees ahead and would pick the free valley nearest the goal sector,
    // which is often straight on, away from the route.
    last_free_ms_ = now_ms;
    sh_.out = NavTwist{0.0, std::copysign(sh_.cfg.reactive_turn_rad_s, to_target)};
    return SkillStatus::kRunning;
  }
  // A corner the carrot waits at, or the goal, in sight: straight at it while
  // the chair-wide corridor is free beyond it. VFH+ knows directions, not
  // distances: a wall beyond a near target closes the target's direction.
  const Point2 goal_c = to_chair(sh_.pose, sh_.goal);
  const double goal_m = std::hypot(goal_c.x_m, goal_c.y_m);
  const double tgt_m = std::hypot(tgt_c.x_m, tgt_c.y_m);
  const bool stop_point = po.corner_m >= 0.0 || po.done || goal_m < sh_.cfg.goal_in_sight_m;
  const double reach_m = po.corner_m >= 0.0 ? carrot_.config().corner_reach_m : sh_.cfg.goal_tolerance_m;
  if (!exiting && stop_point && tgt_m < sh_.cfg.goal_in_sight_m &&
      sh_.factors.corridor_distance_m(sh_.snapshot->laser, to_target) >
          std::max(tgt_m - reach_m, 0.0) + sh_.cfg.goal_in_sight_clear_m) {
    last_free_ms_ = now_ms;
    const double v = std::min(arrive_speed(tgt_m), sh_.cfg.goal_in_sight_v_mps);
    const double omega_max = vfh_.config().omega_max_rad_s;
    sh_.out = NavTwist{v, std::clamp(vfh_.config().k_omega * to_target, -omega_max, omega_max)};
    return SkillStatus::kRunning;
  }
  // Round something the map does not have, on the local planner's path.
  NavTwist local{};
  if (sh_.local_active && follow_local(sh_, now_ms, local)) {
    last_free_ms_ = now_ms;
    sh_.out = local;
    return SkillStatus::kRunning;
  }
  const VfhResult r = vfh_.step(sh_.snapshot->laser, to_target, sh_.speed_mps);
  if (!r.ok && follow_local(sh_, now_ms, local)) {
    last_free_ms_ = now_ms;
    sh_.out = local;
    return SkillStatus::kRunning;
  }
  if (r.narrow) {
    go_straight(Straight::kDoorway);
  } else if (exiting) {
    last_free_ms_ = now_ms;
    sh_.out = hold_heading();
    return SkillStatus::kRunning;
  }
  if (r.ok) {
    last_free_ms_ = now_ms;
    // Arrive at the corner the carrot waits at (and at the goal) without overshoot.
    double v = r.v_mps;
    const double stop_m = po.corner_m >= 0.0 ? po.corner_m : (po.done ? goal_m : -1.0);
    if (stop_m >= 0.0) v = std::min(v, arrive_speed(stop_m));
    sh_.out = NavTwist{v, r.omega_rad_s};
  } else if (now_ms - last_free_ms_ > sh_.cfg.reactive_blocked_ms) {
    sh_.fail_reason = "reactive: no free direction";
  }
  return SkillStatus::kRunning;
}

// ---- deliberative: pure pursuit, VFH+ detour when the path is blocked ----

bool DeliberativeUnit::handles(ActionKind a) const noexcept { return is_navigation(a); }

bool DeliberativeUnit::start(const cas::SkillParams& p, std::int64_t now_ms) noexcept {
  if (!p.has_pose) return false;
  set_goal(sh_, p, now_ms);
  const bool ok = load_path(sh_, pursuit_, p);
  vfh_.reset();
  detour_ = false;
  clear_steps_ = 0;
  running_ = ok;
  sh_.local_active = false;
  return ok;
}

SkillStatus DeliberativeUnit::step(std::int64_t now_ms) noexcept {
  if (!running_) return SkillStatus::kRunning;
  const PursuitOutput po = pursuit_.step(sh_.pose, sh_.speed_mps);
  if (po.done) {
    running_ = false;
    return SkillStatus::kDone;
  }
  sh_.target = po.lookahead;
  if (sh_.snapshot == nullptr) return SkillStatus::kRunning;
  const double dir = goal_direction(sh_, po.lookahead);
  const double free_m = sh_.factors.unexpected_distance_m(sh_.snapshot->laser, sh_.pose, dir);
  const bool blocked = free_m < sh_.cfg.path_blocked_m;
  if (!detour_ && blocked) {
    detour_ = true;
    ++detours_;
    detour_since_ms_ = now_ms;
    clear_steps_ = 0;
    vfh_.reset();
  }
  if (detour_) {
    clear_steps_ = blocked ? 0 : clear_steps_ + 1;
    if (clear_steps_ >= sh_.cfg.rejoin_clear_steps) {
      detour_ = false;
      pursuit_.rejoin(Point2{sh_.pose.x_m, sh_.pose.y_m});
    } else if (now_ms - detour_since_ms_ > sh_.cfg.detour_max_ms) {
      sh_.fail_reason = "deliberative: path blocked";
      return SkillStatus::kRunning;
    } else {
      NavTwist local{};
      const bool was_local = sh_.local_active;
      if (follow_local(sh_, now_ms, local)) {
        detour_since_ms_ = now_ms;  // a way round exists: the go-to's stall clock judges progress
        sh_.out = local;
        return SkillStatus::kRunning;
      }
      if (was_local) {  // round it: back on the route
        detour_ = false;
        pursuit_.rejoin(Point2{sh_.pose.x_m, sh_.pose.y_m});
        sh_.out = NavTwist{po.v_mps, po.omega_rad_s};
        return SkillStatus::kRunning;
      }
      const VfhResult r = vfh_.step(sh_.snapshot->laser, dir, sh_.speed_mps);
      sh_.out = r.ok ? NavTwist{r.v_mps, r.omega_rad_s} : NavTwist{};
      return SkillStatus::kRunning;
    }
  }
  sh_.out = NavTwist{po.v_mps, po.omega_rad_s};
  return SkillStatus::kRunning;
}

// ---- human: the person guides with the joystick ----

bool HumanUnit::handles(ActionKind a) const noexcept { return is_navigation(a); }

bool HumanUnit::add_place(std::string_view label, std::uint16_t index) noexcept {
  if (place_count_ == kPlaceLabels || index > hal::hmi::kMaxPlaceIndex) return false;
  if (!places_[place_count_].label.assign(label)) return false;
  places_[place_count_].index = index;
  ++place_count_;
  return true;
}

void HumanUnit::send(hal::hmi::PromptKind kind, std::uint16_t param) noexcept {
  ++seq_;
  const hal::hmi::Prompt p{seq_, kind, param, sh_.cfg.prompt_timeout_s};
  hal::CanFrame f{};
  if (hal::hmi::encode(p, f)) (void)sh_.push_frame(f);
}

bool HumanUnit::start(const cas::SkillParams& p, std::int64_t now_ms) noexcept {
  std::uint16_t index = hal::hmi::kNoPlace;
  for (std::size_t k = 0; k < place_count_; ++k) {
    if (places_[k].label.view() == p.label.view()) index = places_[k].index;
  }
  if (index == hal::hmi::kNoPlace) return false;  // the person's module would not know the place
  // Arrival: this go-to's goal, not an older one. Without a pose (the
  // Semantic Bridge gives a person the place's words) the goal is the one a
  // robotic unit of this request set, if any (NavShared::goal_is_current).
  if (p.has_pose) set_goal(sh_, p, now_ms);
  send(hal::hmi::PromptKind::kGuide, index);
  active_seq_ = seq_;
  person_done_ = false;
  person_unable_ = false;
  running_ = true;
  ++interventions_;
  return true;
}

void HumanUnit::on_reply(const hal::hmi::Reply& r) noexcept {
  if (!running_ || r.prompt_seq != active_seq_) return;
  if (r.kind == hal::hmi::ReplyKind::kDone) person_done_ = true;
  if (r.kind == hal::hmi::ReplyKind::kRefused || r.kind == hal::hmi::ReplyKind::kUnable) person_unable_ = true;
}

SkillStatus HumanUnit::step(std::int64_t) noexcept {
  if (!running_) return SkillStatus::kRunning;
  if (person_unable_) {
    running_ = false;
    if (!sh_.blocked_reason.empty()) {  // offered when blocked: the go-to fails with the spot
      sh_.fail_reason = sh_.blocked_reason;
      return SkillStatus::kRunning;
    }
    return SkillStatus::kFailed;
  }
  const bool arrived = sh_.goal_set && distance_to_goal(sh_) <= sh_.cfg.goal_tolerance_m;
  if (person_done_ || arrived) {
    if (!person_done_) send(hal::hmi::PromptKind::kCancelPrompt, active_seq_);
    running_ = false;
    return SkillStatus::kDone;
  }
  if (sh_.snapshot != nullptr) {
    const hal::JoystickState& j = sh_.snapshot->joystick;
    // The joystick passes through only while the person holds the enable switch;
    // the Sentry limits the result like any other command.
    sh_.out = j.deadman ? NavTwist{static_cast<double>(j.y) * sh_.cfg.human_v_max_mps,
                                   static_cast<double>(j.x) * sh_.cfg.human_omega_max_rad_s}
                        : NavTwist{};
  }
  return SkillStatus::kRunning;
}

void HumanUnit::cancel() noexcept {
  if (running_) send(hal::hmi::PromptKind::kCancelPrompt, active_seq_);
  running_ = false;
}

// ---- the agent ----

NavigationalAgent::NavigationalAgent(cas::MessagePort& port, acl::AgentId me, acl::AgentId world,
                                     const NavConfig& cfg) noexcept
    : CasAgent(port, me) {
  sh_.cfg = cfg;
  (void)add_skill_unit(deliberative_);
  (void)add_skill_unit(reactive_);
  (void)add_skill_unit(human_);
  (void)add_skill_unit(stop_);
  set_selector(selector_);
  set_reselect_period_ms(cfg.reselect_period_ms);
  (void)add_capability("go-to");
  (void)add_capability("follow-path");
  (void)add_capability("stop");
  (void)believe_capable(world, "pose", true);
  (void)believe_capable(world, "label", true);
}

double NavigationalAgent::take_reward(bool arrived, bool failed) noexcept {
  const cas::SkillUnit* u = active_unit();
  learning::NavAction a = learning::NavAction::kReactive;
  if (u == &human_) a = learning::NavAction::kHuman;
  else if (u == &deliberative_) a = learning::NavAction::kDeliberative;
  else if (u != &reactive_) {
    (void)reward_.take(a, 2, 2, false);  // the stop unit: nothing to learn
    return 0.0;
  }
  const FactorValues& f = sh_.factors.values();
  const learning::NavRewardTerms t = learning::nav_reward_terms(reward_.take(
      a, static_cast<std::uint8_t>(f.robot_energy), static_cast<std::uint8_t>(f.human_energy), arrived, failed));
  total_reward_ += t.total();
  const double given =
      sh_.cfg.learner_reward == learning::NavLearnerReward::kCostToGo ? t.without_progress() : t.total();
  learner_reward_sum_ += given;
  return given;
}

double NavigationalAgent::step_reward() noexcept { return take_reward(false, false); }

// The unit ended the step: done (arrived) or failed (gave it up).
double NavigationalAgent::skill_reward(bool done) noexcept { return take_reward(done, !done); }

void NavigationalAgent::watch_the_way(std::int64_t now_ms) noexcept {
  const cas::SkillUnit* unit = active_unit();
  const bool robotic = unit == &reactive_ || unit == &deliberative_;
  if (active_action() != excuse_action_) {  // a new go-to (or none): start afresh
    excuse_ = Excuse::kNone;
    blocked_since_ms_ = -1;
    excuse_action_ = active_action();
    sh_.blocked_reason = {};
    excuses_this_go_to_ = 0;
  }
  if (excuse_ == Excuse::kOffered || active_action() == cas::kNoTerm || sh_.snapshot == nullptr) return;
  if (!robotic) {
    blocked_since_ms_ = -1;
    return;
  }
  const double dir = goal_direction(sh_, sh_.target);
  const double ahead_m = sh_.factors.unexpected_distance_m(sh_.snapshot->laser, sh_.pose, dir);
  const bool standing = std::fabs(sh_.speed_mps) < 0.05;
  const bool blocked = ahead_m < sh_.cfg.excuse_distance_m;
  if (excuse_ == Excuse::kWaiting) {
    if (!blocked || sh_.local_active) {  // they stepped aside (or went on), or there is room now: drive on
      ++ways_cleared_;
      excuse_ = Excuse::kNone;
      blocked_since_ms_ = -1;
      sh_.factors.restart_progress(now_ms);
      return;
    }
    if (now_ms - excused_at_ms_ < sh_.cfg.excuse_wait_ms && excuses_this_go_to_ <= kMaxExcuses) {
      sh_.fail_reason = {};  // the units' give-up clocks are held while we wait
      sh_.factors.restart_progress(now_ms);
      return;
    }
    // Still in the way: the person may take the wheel; else the go-to fails with the spot.
    char text[96];
    std::snprintf(text, sizeof text, "blocked by something not in the map at (%.2f, %.2f)", blocked_at_.x_m,
                  blocked_at_.y_m);
    blocked_text_.clear();
    (void)blocked_text_.assign(std::string_view{text});
    sh_.blocked_reason = blocked_text_.view();
    if (sh_.cfg.offer_human_when_blocked && switch_unit(human_)) {
      ++human_offers_;
      excuse_ = Excuse::kOffered;
      sh_.fail_reason = {};
      return;
    }
    excuse_ = Excuse::kNone;
    sh_.fail_reason = blocked_text_.view();
    return;
  }
  if (!blocked || !standing) {
    blocked_since_ms_ = -1;
    return;
  }
  if (sh_.cfg.excuse_after_ms <= 0) return;
  if (blocked_since_ms_ < 0) blocked_since_ms_ = now_ms;
  // Standing with it in the way: no unit gives up before the chair has asked.
  sh_.fail_reason = {};
  if (now_ms - blocked_since_ms_ < sh_.cfg.excuse_after_ms) return;
  // Stood long enough with it in the way: say so to whoever it is.
  const double heading = sh_.pose.theta_rad + dir;
  blocked_at_ = Point2{sh_.pose.x_m + std::cos(heading) * ahead_m, sh_.pose.y_m + std::sin(heading) * ahead_m};
  ++excuses_this_go_to_;
  if (excuses_this_go_to_ <= kMaxExcuses) {
    human_.say(hal::hmi::kInfoExcuseMe);
    ++excuses_;
  }
  excuse_ = Excuse::kWaiting;
  excused_at_ms_ = now_ms;
  sh_.fail_reason = {};
  sh_.factors.restart_progress(now_ms);
}

bool StopUnit::start(const cas::SkillParams& /*p*/, std::int64_t /*now_ms*/) noexcept {
  running_ = true;
  return true;
}

cas::SkillStatus StopUnit::step(std::int64_t /*now_ms*/) noexcept {
  sh_.out = NavTwist{};
  if (!running_) return cas::SkillStatus::kRunning;
  if (std::fabs(sh_.speed_mps) < 0.05) {
    running_ = false;
    return cas::SkillStatus::kDone;
  }
  return cas::SkillStatus::kRunning;
}

bool NavigationalAgent::set_planned_path(std::span<const Point2> waypoints) noexcept {
  if (waypoints.empty()) {
    sh_.planned_count = 0;
    return true;
  }
  return set_planned_path(waypoints, waypoints.back());
}

bool NavigationalAgent::set_planned_path(std::span<const Point2> waypoints, const Point2& for_goal) noexcept {
  if (waypoints.size() > kMaxWaypoints) return false;
  std::copy(waypoints.begin(), waypoints.end(), sh_.planned.begin());
  sh_.planned_count = waypoints.size();
  sh_.planned_for = for_goal;
  sh_.route_segment = 0;
  return true;
}

bool NavigationalAgent::pop_hmi_frame(hal::CanFrame& out) noexcept {
  if (sh_.out_count == 0) return false;
  out = sh_.outbox[sh_.out_head];
  sh_.out_head = (sh_.out_head + 1) % kHmiOutbox;
  --sh_.out_count;
  return true;
}

bool NavigationalAgent::feasible(acl::TermView) noexcept {
  // No navigation on a critically low battery: the Sentry would stop it anyway.
  return sh_.snapshot == nullptr || (sh_.snapshot->battery.alarms & hal::kBatteryAlarmCriticalSoc) == 0;
}

NavTwist NavigationalAgent::cycle(const hal::SensorSnapshot& s, const Pose2& pose, std::uint32_t person_alerts,
                                  std::int64_t now_ms) noexcept {
  sh_.snapshot = &s;
  sh_.pose = pose;
  sh_.now_ms = now_ms;
  sh_.speed_mps = sh_.cfg.wheel_radius_m *
                  (static_cast<double>(s.wheels[0].velocity_rad_s) + static_cast<double>(s.wheels[1].velocity_rad_s)) /
                  2.0;
  const Point2 target = active_action() != cas::kNoTerm ? sh_.target
                                                         : Point2{pose.x_m + std::cos(pose.theta_rad),
                                                                  pose.y_m + std::sin(pose.theta_rad)};
  // Every period a navigation unit runs costs its time and effort, also one
  // without a metric goal (the person guiding to a label): a unit that gets
  // nowhere must not look free to the learner.
  const bool driving = active_action() != cas::kNoTerm;
  const double remaining = driving && sh_.goal_set ? remaining_m(sh_) : -1.0;
  const cas::SkillUnit* unit = active_unit();
  const bool navigating = unit == &reactive_ || unit == &deliberative_ || unit == &human_;
  if (navigating && !was_navigating_) sh_.factors.restart_progress(now_ms);  // a new request
  if (!navigating) sh_.goal_is_current = false;  // the next request's units say what its goal is
  was_navigating_ = navigating;
  (void)sh_.factors.update(s, pose, target, person_alerts, now_ms, remaining);
  // This cycle's share of the reward period: progress along the route to the
  // subgoal, the nearest return, the onset of a Sentry stop (one penalty per
  // stop, not per period it lasts: the time cost covers the standing).
  const bool stop_onset = sentry_stop_ && !last_sentry_stop_;
  last_sentry_stop_ = sentry_stop_;
  if (driving) {
    const double d = remaining;
    const double progress = last_goal_distance_m_ >= 0.0 && d >= 0.0 ? last_goal_distance_m_ - d : 0.0;
    last_goal_distance_m_ = d;
    double nearest = 1e9;
    for (std::size_t i = 0; i < s.laser.beam_count && i < s.laser.ranges_m.size(); ++i) {
      const double r = static_cast<double>(s.laser.ranges_m[i]);
      if (std::isfinite(r) && r >= 0.03 && r < nearest) nearest = r;
    }
    const double dt_s = last_cycle_ms_ > 0 ? static_cast<double>(now_ms - last_cycle_ms_) * 1e-3 : 0.0;
    reward_.add_cycle(dt_s, progress, nearest, false, stop_onset);
  } else {
    last_goal_distance_m_ = -1.0;
  }
  last_cycle_ms_ = now_ms;
  sh_.out = NavTwist{};
  step(now_ms);
  watch_the_way(now_ms);
  if (navigating && sh_.goal_is_current && sh_.fail_reason.data() == nullptr && sh_.cfg.stall_fail_ms > 0 &&
      active_unit() == unit &&
      sh_.factors.no_progress_ms(now_ms) > sh_.cfg.stall_fail_ms) {
    // Offered the wheel because the way was blocked: the spot, for the Planner.
    sh_.fail_reason = sh_.blocked_reason.empty() ? std::string_view{"navigation: no progress"} : sh_.blocked_reason;
    ++stalls_;
  }
  if (sh_.fail_reason.data() != nullptr && active_action() != cas::kNoTerm) {
    const std::string_view why = sh_.fail_reason;
    sh_.fail_reason = {};
    fail_active(why);  // the unit's closing reward; cancels it; failure to the requester
    sh_.out = NavTwist{};
  }
  sh_.fail_reason = {};
  if (active_action() == cas::kNoTerm) sh_.out = NavTwist{};
  sh_.snapshot = nullptr;  // the caller's snapshot is only valid during this cycle
  return sh_.out;
}

}  // namespace marca::agents::navigational
