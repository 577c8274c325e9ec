// The simulated person: reaction delays, guiding with the joystick, doors,
// routes, fatigue and scripted commands (see person.hpp).
#include "marca/sim/human/person.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace marca::sim::human {

namespace hmi = hal::hmi;

namespace {
constexpr double kNsPerS = 1e9;
std::int64_t to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }
double wrap_pi(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}
}  // namespace

std::optional<std::uint16_t> place_index(const Places& places, const std::string& name) {
  for (std::size_t i = 0; i < places.places.size() && i <= hmi::kMaxPlaceIndex; ++i) {
    if (places.places[i].name == name) return static_cast<std::uint16_t>(i);
  }
  return std::nullopt;
}

std::optional<std::uint16_t> door_index(const Places& places, const std::string& name) {
  for (std::size_t i = 0; i < places.doors.size() && i <= hmi::kMaxPlaceIndex; ++i) {
    if (places.doors[i].name == name) return static_cast<std::uint16_t>(i);
  }
  return std::nullopt;
}

CommandsResult commands_from_scenario(const Scenario& scenario, const Places& places) {
  CommandsResult r;
  for (const UserCommand& c : scenario.commands) {
    ScriptedCommand s{};
    s.at_s = c.at_s;
    s.text = c.text;
    switch (c.kind) {
      case CommandKind::kGoTo: {
        s.kind = hmi::UserCommandKind::kGoTo;
        const auto idx = place_index(places, c.target);
        if (!idx) {
          r.error = scenario.file + ":" + std::to_string(c.line) + ": command '" + c.text +
                    "': no place named '" + c.target + "' in " + places.file;
          r.commands.clear();
          return r;
        }
        s.place = *idx;
        break;
      }
      case CommandKind::kStop: s.kind = hmi::UserCommandKind::kStop; break;
      case CommandKind::kCancel: s.kind = hmi::UserCommandKind::kCancel; break;
    }
    r.commands.push_back(s);
  }
  return r;
}

Person::Person(const PersonConfig& cfg, devices::UserInputEmulator& module)
    : cfg_(cfg), module_(module), rng_(cfg.seed == 0 ? 0x853C49E6748FEA9Bull : cfg.seed),
      fatigue_(std::clamp(cfg.fatigue.initial, 0.0, 1.0)) {
  std::stable_sort(cfg_.commands.begin(), cfg_.commands.end(),
                   [](const ScriptedCommand& a, const ScriptedCommand& b) { return a.at_s < b.at_s; });
  if (cfg_.reaction_max_s < cfg_.reaction_min_s) cfg_.reaction_max_s = cfg_.reaction_min_s;
  if (cfg_.door_max_s < cfg_.door_min_s) cfg_.door_max_s = cfg_.door_min_s;
}

void Person::set_guide_path(std::vector<Point2> waypoints) {
  path_ = std::move(waypoints);
  task_.waypoint = 0;
}

double Person::uniform() noexcept {
  // splitmix64: one 64-bit state, reproducible across platforms.
  rng_ += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = rng_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

double Person::gaussian() noexcept {
  const double u1 = std::max(uniform(), 1e-12);
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double Person::reaction_s() noexcept {
  const double base = cfg_.reaction_min_s + (cfg_.reaction_max_s - cfg_.reaction_min_s) * uniform();
  return base * (1.0 + cfg_.fatigue.slowdown * fatigue_);
}

void Person::send_reply(std::uint16_t seq, hmi::ReplyKind kind, std::uint8_t choice,
                        std::int64_t now_ns) {
  hmi::Reply r{seq, kind, choice};
  add_effort(cfg_.fatigue.prompt_cost);
  last_reply_ = r;
  last_reply_ns_ = now_ns;
  if (!module_.reply(r)) {
    ++counters_.replies_refused_by_module;
    if (outbox_count_ < kMaxOutbox) outbox_[outbox_count_++] = r;
    return;
  }
  ++counters_.replies_sent;
}

void Person::finish_task(hmi::ReplyKind kind, std::int64_t now_ns) {
  if (!task_.active) return;
  const bool guide = task_.prompt.kind == hmi::PromptKind::kGuide;
  send_reply(task_.prompt.seq, kind, 0, now_ns);
  if (guide) {
    if (kind == hmi::ReplyKind::kDone) ++counters_.guides_done;
    else ++counters_.guides_unable;
  }
  task_ = Task{};
  path_.clear();
  stick_ = hal::JoystickState{};
}

void Person::react(const hmi::Prompt& p, std::int64_t now_ns) {
  const bool too_tired = fatigue_ > cfg_.fatigue.unable_above;
  switch (p.kind) {
    case hmi::PromptKind::kGuide:
    case hmi::PromptKind::kOpenDoor:
    case hmi::PromptKind::kCallElevator: {
      if (too_tired) {
        send_reply(p.seq, hmi::ReplyKind::kUnable, 0, now_ns);
        if (p.kind == hmi::PromptKind::kGuide) ++counters_.guides_unable;
        return;
      }
      // A new task replaces the one in hand; the old one is answered, not left hanging.
      if (task_.active) finish_task(hmi::ReplyKind::kUnable, now_ns);
      task_.active = true;
      task_.prompt = p;
      task_.started_ns = now_ns;
      task_.waypoint = 0;
      if (p.kind == hmi::PromptKind::kOpenDoor) {
        const double d = cfg_.door_min_s + (cfg_.door_max_s - cfg_.door_min_s) * uniform();
        task_.action_due_ns = now_ns + to_ns(d);
      } else if (p.kind == hmi::PromptKind::kCallElevator) {
        task_.action_due_ns = now_ns + to_ns(cfg_.elevator_s);
      }
      send_reply(p.seq, hmi::ReplyKind::kAck, 0, now_ns);
      return;
    }
    case hmi::PromptKind::kConfirmRoute:
      send_reply(p.seq, uniform() < cfg_.confirm_probability ? hmi::ReplyKind::kAck : hmi::ReplyKind::kRefused,
                 0, now_ns);
      return;
    case hmi::PromptKind::kPickRoute: {
      const unsigned n = std::clamp<unsigned>(p.param, hmi::kMinRouteChoices, hmi::kMaxRouteChoices);
      unsigned k = 0;
      if (uniform() >= cfg_.prefer_first_route_probability) {
        k = 1u + static_cast<unsigned>(uniform() * (n - 1u));
        if (k >= n) k = n - 1u;
      }
      send_reply(p.seq, hmi::ReplyKind::kPicked, static_cast<std::uint8_t>(k), now_ns);
      return;
    }
    case hmi::PromptKind::kInfo:
      send_reply(p.seq, hmi::ReplyKind::kAck, 0, now_ns);
      return;
    case hmi::PromptKind::kCancelPrompt:
      // Withdrawn: the person lets go and answers nothing (the controller knows).
      if (task_.active && task_.prompt.seq == p.param) {
        task_ = Task{};
        path_.clear();
        stick_ = hal::JoystickState{};
      }
      // A withdrawn prompt not yet reacted to is forgotten too.
      for (std::size_t i = 0; i < noticed_count_;) {
        if (noticed_[i].prompt.seq == p.param && noticed_[i].prompt.kind != hmi::PromptKind::kCancelPrompt) {
          for (std::size_t k = i; k + 1 < noticed_count_; ++k) noticed_[k] = noticed_[k + 1];
          --noticed_count_;
        } else {
          ++i;
        }
      }
      return;
  }
}

std::optional<Point2> Person::guide_target() {
  while (task_.waypoint < path_.size()) {
    const Point2& w = path_[task_.waypoint];
    const bool last = task_.waypoint + 1 == path_.size();
    const double d = std::hypot(w.x_m - pose_.x_m, w.y_m - pose_.y_m);
    if (last || d > cfg_.waypoint_radius_m) return w;
    ++task_.waypoint;
  }
  if (!path_.empty()) return path_.back();
  if (places_ != nullptr && task_.prompt.param < places_->places.size()) {
    const Pose2& p = places_->places[task_.prompt.param].pose;
    return Point2{p.x_m, p.y_m};
  }
  return std::nullopt;
}

void Person::drive(std::int64_t now_ns) {
  if (now_ns < next_control_ns_) return;
  next_control_ns_ = now_ns + to_ns(cfg_.control_period_s);
  const auto target = guide_target();
  if (!target) {
    finish_task(hmi::ReplyKind::kUnable, now_ns);  // nowhere to go: the index is not a place
    return;
  }
  const double dx = target->x_m - pose_.x_m;
  const double dy = target->y_m - pose_.y_m;
  const double dist = std::hypot(dx, dy);
  const bool final_leg = path_.empty() || task_.waypoint + 1 >= path_.size();
  if (final_leg && dist <= cfg_.goal_tolerance_m) {
    finish_task(hmi::ReplyKind::kDone, now_ns);
    return;
  }
  const double err = wrap_pi(std::atan2(dy, dx) - pose_.theta_rad);
  double x = std::clamp(cfg_.turn_gain * err, -1.0, 1.0);  // + = turn left (CCW)
  // Forward only while roughly facing the target; beyond turn_on_spot_rad the
  // person turns on the spot first (a chair 1.1 m long driven forward while
  // turning sweeps its footrests into door frames).
  const double c0 = std::cos(cfg_.turn_on_spot_rad);
  const double facing = std::clamp((std::cos(err) - c0) / (1.0 - c0), 0.0, 1.0);
  double y = cfg_.max_forward * facing;
  if (final_leg && cfg_.slow_radius_m > 0.0) y *= std::min(1.0, 0.3 + dist / cfg_.slow_radius_m);
  // Hand tremor: noise low-pass filtered between corrections, larger when tired.
  const double sigma = cfg_.joystick_noise * (1.0 + cfg_.fatigue.noise_gain * fatigue_);
  noise_x_ = 0.7 * noise_x_ + 0.3 * sigma * gaussian();
  noise_y_ = 0.7 * noise_y_ + 0.3 * sigma * gaussian();
  x = std::clamp(x + noise_x_, -1.0, 1.0);
  y = std::clamp(y + noise_y_, -1.0, 1.0);
  stick_.x = static_cast<float>(x);
  stick_.y = static_cast<float>(y);
  stick_.deadman = true;
}

void Person::update_fatigue(double dt_s) noexcept {
  if (dt_s <= 0.0) return;
  const double e = std::clamp(std::hypot(static_cast<double>(stick_.x), static_cast<double>(stick_.y)), 0.0, 1.0);
  const auto& f = cfg_.fatigue;
  const double tau = f.recovery_tau_s > 0.0 ? f.recovery_tau_s : 1.0;
  const double d = f.effort_rate_per_s * e * (1.0 - fatigue_) - (1.0 - e) * fatigue_ / tau;
  fatigue_ = std::clamp(fatigue_ + d * dt_s, 0.0, 1.0);
  if (e > 0.1) counters_.joystick_time_s += dt_s;
}

void Person::update_alert(std::int64_t now_ns) {
  if (cfg_.alert_distance_m <= 0.0) return;
  const double near_m = cfg_.alert_distance_m * (1.0 + fatigue_);
  // A person who is driving (guiding) steers clear instead of pressing stop.
  if (alert_armed_ && !guiding() && clearance_m_ < near_m && std::fabs(speed_mps_) > 0.05) {
    alert_armed_ = false;
    alert_press_ns_ = now_ns + to_ns(reaction_s());
    alert_release_ns_ = alert_press_ns_ + to_ns(cfg_.alert_press_s);
  }
  if (!alert_armed_ && alert_release_ns_ == 0 && clearance_m_ > near_m + cfg_.alert_rearm_m) alert_armed_ = true;
  alert_pressing_ = false;
  if (alert_release_ns_ != 0 && now_ns >= alert_press_ns_) {
    if (!alert_counted_) {
      alert_counted_ = true;
      ++counters_.alerts;
      add_effort(cfg_.fatigue.prompt_cost);
    }
    if (now_ns >= alert_release_ns_) {
      alert_release_ns_ = 0;
      alert_counted_ = false;
    } else {
      alert_pressing_ = true;
    }
  }
}

void Person::step(std::int64_t now_ns) {
  const double dt_s = stepped_ ? static_cast<double>(now_ns - last_ns_) / kNsPerS : 0.0;
  stepped_ = true;
  last_ns_ = now_ns;
  update_fatigue(dt_s);

  // Replies the module could not take last time go first, in order.
  while (outbox_count_ > 0 && module_.reply(outbox_[0])) {
    for (std::size_t k = 0; k + 1 < outbox_count_; ++k) outbox_[k] = outbox_[k + 1];
    --outbox_count_;
    ++counters_.replies_sent;
  }

  hmi::Prompt p{};
  while (module_.poll_prompt(p)) {
    ++counters_.prompts_seen;
    if (p.kind == hmi::PromptKind::kInfo && announcer_) announcer_(p.param);
    if (noticed_count_ < kMaxNoticed) noticed_[noticed_count_++] = Noticed{p, now_ns + to_ns(reaction_s())};
  }
  // React in the order noticed (each has its own delay; a later one can be first).
  for (std::size_t i = 0; i < noticed_count_;) {
    if (now_ns >= noticed_[i].at_ns) {
      const hmi::Prompt q = noticed_[i].prompt;
      for (std::size_t k = i; k + 1 < noticed_count_; ++k) noticed_[k] = noticed_[k + 1];
      --noticed_count_;
      react(q, now_ns);
      i = 0;
    } else {
      ++i;
    }
  }

  if (task_.active) {
    const std::uint8_t limit_s = task_.prompt.timeout_s;
    if (limit_s > 0 && now_ns - task_.started_ns > static_cast<std::int64_t>(limit_s) * 1'000'000'000) {
      finish_task(hmi::ReplyKind::kUnable, now_ns);
    } else if (task_.prompt.kind == hmi::PromptKind::kGuide) {
      if (!paused_) drive(now_ns);
    } else if (now_ns >= task_.action_due_ns) {
      bool ok = false;
      if (task_.prompt.kind == hmi::PromptKind::kOpenDoor) {
        ok = door_opener_ && door_opener_(task_.prompt.param);
        if (ok) ++counters_.doors_opened;
        else ++counters_.doors_failed;
      } else {
        ok = elevator_caller_ && elevator_caller_(task_.prompt.param);
      }
      add_effort(cfg_.fatigue.door_cost);
      finish_task(ok ? hmi::ReplyKind::kDone : hmi::ReplyKind::kUnable, now_ns);
    }
  }

  while (next_command_ < cfg_.commands.size() && now_ns >= to_ns(cfg_.commands[next_command_].at_s)) {
    const ScriptedCommand& c = cfg_.commands[next_command_];
    if (!module_.command(c.kind, c.place)) break;  // module outbox full: say it again next step
    ++counters_.commands_sent;
    ++next_command_;
    // Saying it, the person acts on it: "stop" lets go of the stick until
    // "resume"; "cancel" drops the guiding task (the controller cancels it).
    if (c.kind == hmi::UserCommandKind::kStop) {
      paused_ = true;
      stick_ = hal::JoystickState{};
    } else if (c.kind == hmi::UserCommandKind::kCancel) {
      paused_ = false;
      if (task_.active && task_.prompt.kind == hmi::PromptKind::kGuide) task_ = Task{};
      path_.clear();
      stick_ = hal::JoystickState{};
    } else if (c.kind == hmi::UserCommandKind::kResume) {
      paused_ = false;
    }
  }
  update_alert(now_ns);

  stick_.buttons = alert_pressing_ ? cfg_.alert_button : std::uint16_t{0};
  const bool deflected = std::hypot(static_cast<double>(stick_.x), static_cast<double>(stick_.y)) > 0.1;
  if (deflected && !deflected_) ++counters_.joystick_actuations;
  deflected_ = deflected;
  module_.set_joystick(stick_);
}

}  // namespace marca::sim::human
