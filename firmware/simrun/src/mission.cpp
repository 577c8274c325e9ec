// The mission runner: the controller hosted in lockstep or in real time
// against the simulator side (sim_side.hpp: inputs, physics, laser, devices,
// person, bus, fault bookkeeping, shared with `marca chair`), the agents'
// figures and the outputs.
#include "marca/simrun/mission.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "marca/acl/bus.hpp"
#include "marca/acl/codec.hpp"
#include "marca/agents/cas/selector.hpp"
#include "marca/controller/controller.hpp"
#include "marca/hal/canhal/can_hal.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/report.hpp"
#include "marca/rt/rt_setup.hpp"
#include "marca/seqdiag/seqdiag.hpp"
#include "marca/simrun/bridge_port.hpp"
#include "marca/simrun/decision_trace.hpp"
#include "marca/simrun/outputs.hpp"
#include "marca/simrun/sim_side.hpp"
#include "marca/team/chair_team.hpp"
#include "marca/team/team.hpp"
#include "marca/team/world_files.hpp"

namespace marca::simrun {

namespace fs = std::filesystem;
using sim::FaultKind;

namespace {

// Lockstep: the controller talks to its bus node directly; this port records
// what passes (single thread, so writing the capture here is fine).
class TapPort final : public hal::CanPort {
 public:
  TapPort(hal::CanPort& inner, rt::Clock& clock, FrameRecorder* rec)
      : inner_(inner), clock_(clock), rec_(rec) {}
  [[nodiscard]] hal::SendResult send(const hal::CanFrame& f) noexcept override {
    const hal::SendResult r = inner_.send(f);
    if (r == hal::SendResult::kOk && rec_ != nullptr) rec_->record(f, clock_.now_ns());
    return r;
  }
  [[nodiscard]] hal::RecvResult receive(hal::CanFrame& out) noexcept override {
    const hal::RecvResult r = inner_.receive(out);
    if (r == hal::RecvResult::kFrame && rec_ != nullptr && !out.is_error())
      rec_->record(out, clock_.now_ns());
    return r;
  }
  [[nodiscard]] hal::BusState bus_state() const noexcept override { return inner_.bus_state(); }
  [[nodiscard]] const hal::CanCounters& counters() const noexcept override {
    return inner_.counters();
  }
  [[nodiscard]] bool set_filters(const hal::CanFilterSet& f) noexcept override {
    return inner_.set_filters(f);
  }
  [[nodiscard]] bool fd_enabled() const noexcept override { return inner_.fd_enabled(); }

 private:
  hal::CanPort& inner_;
  rt::Clock& clock_;
  FrameRecorder* rec_;
};

// UTC of loop time 0 in the simulator (2026-12-13T00:00:00Z): a fixed epoch
// so the :X-timestamp of every message, and so acl.log, is the same each run.
constexpr std::int64_t kSimEpochMs = 1'797'120'000'000;

controller::ControllerConfig controller_config(const sim::World& world) {
  controller::ControllerConfig c;
  // The controller is configured for the chair it drives (firmware/config:
  // geometry), here the simulated one.
  c.geometry.wheel_radius_m = world.chair().wheel_radius_m;
  c.geometry.track_m = world.chair().track_m;
  return c;
}

// ---------------------------------------------------------------------------
// The mission: paths for the commands, fault bookkeeping, outputs.

class Mission {
 public:
  Mission(const MissionOptions& o, Inputs& in)
      : o_(o), in_(in), field_(in.map.grid), progress_(!o.quiet && o.progress, "sim") {}

  bool prepare(MissionResult& res) {
    const sim::Scenario& sc = in_.scenario;
    res.out_dir = o_.out_dir.empty() ? "out/sim-" + sc.name : o_.out_dir;
    std::error_code ec;
    fs::create_directories(res.out_dir, ec);
    if (ec) {
      res.exit_code = 1;
      res.error = "cannot create " + res.out_dir + ": " + ec.message();
      return false;
    }
    traj_.open(res.out_dir + "/trajectory.csv");
    acl_.open(res.out_dir + "/acl.log");
    if (!traj_ || !acl_) {
      res.exit_code = 1;
      res.error = "cannot write into " + res.out_dir;
      return false;
    }
    traj_ << kTrajectoryHeader;
    std::string err;
    if (!capture_.open(o_.pcap_path, o_.candump_path, err)) {
      res.exit_code = 1;
      res.error = err;
      return false;
    }
    FaultBook::add_records(sc.faults, summary_.faults);
    summary_.scenario = sc.name;
    summary_.goal = sc.goal;
    summary_.seed = sc.seed;
    summary_.mode = o_.realtime ? "realtime" : "lockstep";
    return true;
  }

  MissionResult run() {
    MissionResult res;
    if (!prepare(res)) return res;
    const auto wall0 = std::chrono::steady_clock::now();
    if (o_.realtime) {
      run_realtime(res);
    } else {
      run_lockstep(res);
    }
    summary_.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (res.exit_code != 0) return res;
    finish(res);
    return res;
  }

 private:
  // ---- lockstep
  static void sleep_hook(void* ctx, std::int64_t /*from_ns*/, std::int64_t to_ns) noexcept {
    auto* self = static_cast<Mission*>(ctx);
    while (self->sim_->now_ns + kMsNs <= to_ns) self->sim_->step_ms();
  }

  void run_lockstep(MissionResult& res) {
    sim_ = std::make_unique<SimSide>(in_, in_.scenario.seed);
    rt::SimClock clock;
    clock.set_sleep_hook(&Mission::sleep_hook, this);
    TapPort port(*sim_->controller_node, clock, capture_.active() ? &capture_ : nullptr);
    hal::canhal::CanHal hal(port, clock);
    controller::Controller ctl(hal, clock, controller_config(sim_->world));
    if (!attach_team(ctl, res)) return;
    team::Team& tm = *team_;
    const hal::LifecycleResult started = ctl.start();
    if (!started.ok) {
      res.exit_code = 1;
      res.error = "controller start failed: " + std::string(started.reason);
      return;
    }
    // The mission clock starts when the controller runs (bring-up took bus time).
    t0_ns_ = sim_->now_ns;
    sim_->schedule_faults(in_.scenario.faults, t0_ns_);
    const std::int64_t end_ns = t0_ns_ + to_ns(in_.scenario.duration_s);
    std::uint64_t last_joystick = 0;
    std::int64_t next_row_ns = t0_ns_;
    const std::int64_t row_ns = std::max<std::int64_t>(kMsNs, to_ns(o_.trajectory_period_s));
    std::size_t freeze_idx = 0;
    while (true) {
      const std::int64_t now = sim_->now_ns;
      const std::int64_t t = now - t0_ns_;
      // Controller freeze: the controller's loop does not run, the world goes on.
      while (freeze_idx < in_.scenario.faults.size()) {
        const sim::FaultInjection& f = in_.scenario.faults[freeze_idx];
        if (f.kind != FaultKind::kControllerFreeze || to_ns(f.at_s) > t) {
          if (f.kind != FaultKind::kControllerFreeze) {
            ++freeze_idx;
            continue;
          }
          break;
        }
        const std::int64_t until = now + to_ns(f.duration_s > 0.0 ? f.duration_s : 1.0);
        while (sim_->now_ns + kMsNs <= until) {
          sim_->step_ms();
          observe_sim(CtlView{ctl.safety().stopped(), std::string_view(ctl.safety().reason()),
                              ctl.safety().counters().stops});
        }
        clock.advance_to(sim_->now_ns);
        ++freeze_idx;
      }
      trace_->set_time(to_s(t));
      if (!ctl.run_cycle()) {
        res.exit_code = 1;
        res.error = "the executive refused a cycle";
        return;
      }
      // The World Modeller's estimate of this cycle against the true pose
      // (the simulator stands at the cycle's start, where the snapshot was read).
      const agents::world_modeller::PoseEstimate est = tm.world_modeller().pose();
      if (est.quality != agents::world_modeller::PoseQuality::kNotLocalised)
        sample_localisation(est.pose.x_m, est.pose.y_m, est.pose.theta_rad);
      // The planner lane, between cycles: deterministic in lockstep (marca-fw
      // gives it a thread of its own).
      {
        const auto t0 = std::chrono::steady_clock::now();
        tm.step_planner(clock.now_ns());
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        summary_.navigation.planner_max_ms = std::max(summary_.navigation.planner_max_ms, ms);
        summary_.navigation.planner_total_ms += ms;
      }
      record_plan();
      give_person_the_way();
      // What drove the chair this cycle: the Navigational Agent's skill unit,
      // the person's stick, or nothing.
      const auto& dc = ctl.drive_counters();
      std::string_view skill = tm.active_skill();
      if (ctl.safety().stopped())
        skill = "stopped";
      else if (tm.sequencer().blocked())
        skill = "blocked";
      else if (dc.joystick_cycles != last_joystick && skill != "human")
        skill = "joystick";
      last_joystick = dc.joystick_cycles;
      add_skill_time(summary_, skill, static_cast<double>(ctl.config().period_us) * 1e-6);
      CtlView view{ctl.safety().stopped(), std::string_view(ctl.safety().reason()),
                   ctl.safety().counters().stops};
      observe_sim(view);
      // acl.log: every message the agents exchanged this cycle, and the SKB changes.
      drain_acl(tm, to_s(sim_->now_ns - t0_ns_));
      drain_skb_notes(tm, to_s(sim_->now_ns - t0_ns_));
      if (sim_->now_ns >= next_row_ns) {
        write_row(skill, min_range(ctl.snapshot()));
        next_row_ns += row_ns;
      }
      // The person presses "confirm" after a latched stop, once the chair stands.
      handle_latched(ctl);
      progress_.update(to_s(sim_->now_ns - t0_ns_), in_.scenario.duration_s, *sim_);
      if (mission_over(tm, ctl)) break;
      if (stopped_since_ns_ != 0 && sim_->now_ns - stopped_since_ns_ >= to_ns(o_.stopped_end_s)) {
        summary_.stop_reason = "safety stop: " + std::string(ctl.safety().reason());
        break;
      }
      if (sim_->now_ns >= end_ns) {
        summary_.stop_reason = "duration";
        break;
      }
    }
    end_sim_ns_ = sim_->now_ns;
    write_row("end", min_range(ctl.snapshot()));
    summary_.cycles = ctl.executive().counters().cycles;
    summary_.safety_stops = ctl.safety().counters().stops;
    summary_.final_safety_reason = std::string(ctl.safety().reason());
    summary_.final_hal_reason = std::string(hal.reason());
    collect_team_figures(tm);
    (void)ctl.stop();
    drain_acl(tm, to_s(sim_->now_ns - t0_ns_));
    progress_.end();
  }

  // ---- the agents

  // Builds the team and puts it in the controller's agents slot; false with
  // exit code 2 and the reason in `res`.
  bool attach_team(controller::Controller& ctl, MissionResult& res) {
    std::string err;
    if (!make_team(err)) {
      res.exit_code = 2;
      res.error = err;
      return false;
    }
    ctl.set_planner(team_.get());
    return true;
  }

  bool make_team(std::string& err) {
    world_ = team::world_from_maps(in_.map, in_.places, err);
    if (world_ == nullptr) return false;
    // The chair that is there (the simulated one's wheels and outline), in
    // the same make_team_config() marca-fw uses, with the one stale-laser limit.
    const sim::ChairParams& chair = sim_->world.chair();
    team::ChairShape shape;
    shape.wheel_radius_m = chair.wheel_radius_m;
    shape.track_m = chair.track_m;
    shape.front_m = chair.footprint_front_m;
    shape.rear_m = chair.footprint_rear_m;
    shape.width_m = chair.footprint_width_m;
    team::TeamConfig tc = team::make_team_config(
        shape, world_->model, controller_config(sim_->world).safety.laser_stale_ms);
    tc.nav.learner_reward = o_.nav_learner_reward;
    tc.utc_offset_ms = kSimEpochMs;
    team_ = team::Team::make(world_->model, tc);
    const sim::Pose2 st = in_.scenario.start;
    if (const char* why = team_->configure({st.x_m, st.y_m, st.theta_rad})) {
      err = std::string("the agents could not be set up: ") + why;
      return false;
    }
    // Every Navigational decision goes through the trace (decisions.csv): the
    // caller's selector, or the agent's own (the paper's intuitive rule).
    agents::cas::SmartSelector& inner =
        o_.nav_selector != nullptr ? *o_.nav_selector : team_->navigational().selector();
    const std::size_t rows = static_cast<std::size_t>(in_.scenario.duration_s * 4.0) + 256U;
    trace_ = std::make_unique<DecisionTrace>(inner, rows);
    team_->navigational().set_selector(*trace_);
    return true;
  }

  // The simulated person knows the building: asked to guide the chair to a
  // place, they take the way the Planner found for that step (the corridors,
  // the doors), not a straight line through the walls.
  void give_person_the_way() {
    sim::human::Person& person = sim_->person;
    if (!person.guiding()) {
      guide_given_ = false;
      return;
    }
    if (guide_given_) return;
    guide_given_ = true;
    const std::uint16_t idx = person.task_param();
    if (idx >= in_.places.places.size()) return;
    const std::string& name = in_.places.places[idx].name;
    const team::Leg* leg = team_->leg_for(name);
    if (leg == nullptr) return;  // no plan leg: the person heads for the place
    std::vector<sim::Point2> way;
    // The leg's end is the step's goal (short of a corridor's pose when the
    // corridor is only passed).
    for (std::size_t i = 0; i < leg->count; ++i)
      way.push_back({leg->points[i].x_m, leg->points[i].y_m});
    person.set_guide_path(std::move(way));
  }

  // The planner's newest plan: its grid legs become route.csv.
  void record_plan() {
    const std::uint32_t made = team_->planner().planner_counters().plans_made;
    if (made == plans_recorded_) return;
    plans_recorded_ = made;
    const agents::planner::Plan& p = team_->planner().plan();
    route_csv_.clear();
    summary_.path_length_m = 0.0;
    for (std::size_t k = 0; k < p.count; ++k) {
      const agents::planner::GridPath& g = p.steps[k].path;
      summary_.path_length_m += g.length_m;
      for (std::size_t i = 0; i < g.count; ++i) {
        char b[64];
        std::snprintf(b, sizeof b, "%.3f,%.3f\n", g.points[i].x_m, g.points[i].y_m);
        route_csv_ += b;
      }
    }
  }

  // Ends the run when the person's goal is done (and the chair settled), when
  // it failed, or when the person stopped/cancelled it and nothing moves.
  template <typename Ctl>
  bool mission_over(team::Team& tm, Ctl& ctl) {
    const auto& ac = tm.agenda().agenda_counters();
    const bool still = std::fabs(sim_->world.twist().vx_mps) < kStandstillMps;
    if (ac.done > 0 && !tm.agenda().busy() && still) {
      if (arrived_ns_ == 0) arrived_ns_ = sim_->now_ns;
      if (sim_->now_ns - arrived_ns_ >= to_ns(o_.settle_s)) {
        judge_arrival();
        return true;
      }
      return false;
    }
    if (ac.failed > 0 && !tm.agenda().busy() && tm.agenda().queued() == 0 && still &&
        !ctl.safety().stopped()) {
      summary_.stop_reason = "mission failed (the agents gave up)";
      return true;
    }
    const bool halted = (ac.cancelled > 0 || tm.agenda().stopped()) && !tm.agenda().busy();
    if (halted && still) {
      if (halted_ns_ == 0) halted_ns_ = sim_->now_ns;
      if (sim_->now_ns - halted_ns_ >= to_ns(2.0)) {
        summary_.stop_reason =
            tm.agenda().stopped() ? "stopped by the person" : "cancelled by the person";
        return true;
      }
    } else {
      halted_ns_ = 0;
    }
    return false;
  }

  void collect_team_figures(team::Team& tm) {
    auto& nav = tm.navigational();
    const agents::cas::SelectorLog& log = nav.selector_log();
    summary_.decisions = log.size() + log.overwritten();
    summary_.total_reward = nav.total_reward();
    summary_.learner_reward = nav.learner_reward_sum();
    summary_.unit_choices.clear();
    for (std::size_t i = 0; i < log.size(); ++i) {
      const agents::cas::SelectorLogEntry& e = log.at(i);
      const agents::cas::SkillUnit* u = nullptr;
      std::string name = "none";
      (void)u;
      if (e.unit < 4) name = std::string(unit_name(nav, e.unit));
      bool found = false;
      for (auto& [n, c] : summary_.unit_choices) {
        if (n == name) {
          ++c;
          found = true;
        }
      }
      if (!found) summary_.unit_choices.emplace_back(name, 1);
    }
    summary_.agents_healthy = true;
    summary_.task_facts_left = 0;
    summary_.active_units_left = 0;
    summary_.open_conversations_left = 0;
    for (agents::cas::CasAgent* a : tm.all()) {
      summary_.agents_healthy = summary_.agents_healthy && a->healthy();
      for (std::size_t i = 0; i < a->skb().size(); ++i) {
        const agents::cas::Fact& f = a->skb().at(i);
        if (f.pred == agents::cas::Predicate::kAgent)
          continue;  // capabilities name kinds, not tasks
        const std::string_view h = agents::cas::head_of(a->skb().terms().view(f.term));
        if (h == "plan" || h == "execute-plan" || h == "go-to" || h == "open-door" ||
            h == "confirm-route" || h == "follow-path" || h == "stop") {
          ++summary_.task_facts_left;
        }
      }
      if (a->active_action() != agents::cas::kNoTerm) ++summary_.active_units_left;
      summary_.open_conversations_left += a->iai().open_count();
    }
  }
  static std::string_view unit_name(agents::navigational::NavigationalAgent& nav,
                                    std::uint8_t unit) {
    switch (unit) {
      case 0:
        return nav.deliberative().name();
      case 1:
        return nav.reactive().name();
      case 2:
        return nav.human().name();
      default:
        return "stop";
    }
  }

  // The controller believes it arrived (odometry); the world says whether it did.
  void judge_arrival() {
    double d = 0.0;
    double tol = 0.0;
    goal_distance(in_, sim_->world.pose(), d, tol);
    summary_.arrived = d <= tol;
    char b[160];
    std::snprintf(b, sizeof b, "controller reports arrival %.2f m from the goal (odometry drift)",
                  d);
    summary_.stop_reason = summary_.arrived ? "arrived" : b;
  }

  static double min_range(const hal::SensorSnapshot& s) {
    double m = static_cast<double>(s.laser.range_max_m);
    for (std::size_t i = 0; i < s.laser.beam_count && i < s.laser.ranges_m.size(); ++i) {
      m = std::min(m, static_cast<double>(s.laser.ranges_m[i]));
    }
    return m;
  }

  void write_row(std::string_view skill, double min_range_m) {
    traj_ << format_trajectory_row(sim_->row(to_s(sim_->now_ns - t0_ns_), skill, min_range_m));
  }

  void observe_sim(const CtlView& ctl) {
    book_.observe(to_s(sim_->now_ns - t0_ns_), ctl, *sim_, summary_.faults);
  }

  // One localised estimate against the simulator's true pose now.
  void sample_localisation(double x_m, double y_m, double theta_rad) {
    const sim::Pose2 truth = sim_->world.pose();
    const double e = std::hypot(x_m - truth.x_m, y_m - truth.y_m);
    const double h = std::fabs(std::remainder(theta_rad - truth.theta_rad, 2.0 * M_PI));
    LocalisationError& l = summary_.localisation;
    l.max_error_m = std::max(l.max_error_m, e);
    l.max_heading_error_rad = std::max(l.max_heading_error_rad, h);
    localisation_sq_sum_m2_ += e * e;
    ++l.samples;
  }

  template <typename Ctl>
  void handle_latched(Ctl& ctl) {
    const bool stopped = ctl.safety().stopped();
    const bool still = std::fabs(sim_->world.twist().vx_mps) < kStandstillMps;
    if (!stopped) {
      stopped_since_ns_ = 0;
      still_since_ns_ = 0;
      return;
    }
    if (stopped_since_ns_ == 0) stopped_since_ns_ = sim_->now_ns;
    if (!still) {
      still_since_ns_ = 0;
      return;
    }
    if (still_since_ns_ == 0) still_since_ns_ = sim_->now_ns;
    if (o_.auto_reset_after_s > 0.0 &&
        sim_->now_ns - still_since_ns_ >= to_ns(o_.auto_reset_after_s) &&
        sim_->now_ns >= next_reset_ns_) {
      ctl.request_reset();
      ++resets_asked_;
      next_reset_ns_ = sim_->now_ns + to_ns(1.0);
    }
  }

  void drain_acl(team::Team& tm, double t_s) {
    acl::AclMessage m{};
    team::TeamBus& bus = tm.bus();
    for (acl::Lane lane = 0; lane < team::TeamBus::kLanes; ++lane) {
      while (bus.drain_tap(lane, m))
        acl_ << format_acl_line(t_s, acl::to_string(m, bus.directory()));
    }
  }

  // SKB notes for acl.log (lockstep: every agent is on this thread): the
  // desires and intentions each agent adopted or dropped since the last call,
  // from its SKB's change journal, as "<t> ; <agent> +I Done(...)" lines.
  void drain_skb_notes(team::Team& tm, double t_s) {
    const auto agents = tm.all();
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const agents::cas::SkbJournal& j = agents[k]->skb().journal();
      if (j.size() == 0) continue;
      std::uint64_t from = std::max(journal_seen_[k] + 1U, j.first_seq());
      if (journal_seen_[k] + 1U < j.first_seq() && journal_seen_[k] != 0) ++summary_.skb_notes_lost;
      for (std::uint64_t seq = from; seq <= j.last_seq(); ++seq) {
        const agents::cas::JournalEntry* e = j.find(seq);
        if (e == nullptr) continue;
        char buf[192];
        const std::size_t n =
            agents::cas::format_journal_entry(*e, buf, sizeof buf, &tm.bus().directory());
        const std::string_view text(buf, std::min(n, sizeof buf - 1));
        if (text.size() < 2 || (text[1] != 'I' && text[1] != 'D'))
          continue;  // beliefs are too many to draw
        if (text.find("(pose robot") != std::string_view::npos)
          continue;  // the pose stream, every 0.2 s
        char head[64];
        std::snprintf(head, sizeof head, "%.3f ; ", t_s);
        acl_ << head << tm.bus().directory().name(agents[k]->id()) << ' ' << text << '\n';
      }
      journal_seen_[k] = j.last_seq();
    }
  }

  // ---- real time
  void run_realtime(MissionResult& res);

  void finish(MissionResult& res) {
    book_.finish(summary_.faults);
    fill_world_summary(*sim_, t0_ns_, end_sim_ns_, summary_);
    if (team_ != nullptr) {
      NavigationSummary& n = summary_.navigation;
      const agents::navigational::NavigationalAgent& nav = team_->navigational();
      n.local_paths = nav.local_paths();
      n.excuses = nav.excuses();
      n.ways_cleared = nav.ways_cleared();
      n.human_offers = nav.human_offers();
      n.plans = team_->planner().planner_counters().plans_made;
      n.blocked_marks = team_->planner().planner_counters().blocked_marks;
      n.excuses_heard = sim_->world.excuses_heard();
    }
    LocalisationError& loc = summary_.localisation;
    if (loc.samples > 0)
      loc.rms_error_m = std::sqrt(localisation_sq_sum_m2_ / static_cast<double>(loc.samples));
    if (summary_.stop_reason.empty()) summary_.stop_reason = "duration";
    summary_.remaining_route_m =
        summary_.arrived ? 0.0 : route_left(in_, field_, {summary_.final_x_m, summary_.final_y_m});
    traj_.close();
    acl_.close();
    if (o_.write_files) {
      std::ofstream route(res.out_dir + "/route.csv");
      route << "x_m,y_m\n" << route_csv_;
      if (trace_) {
        std::array<std::string, agents::cas::kSkillUnits> names{};
        for (std::uint8_t k = 0; k < names.size(); ++k)
          names[k] = std::string(unit_name(team_->navigational(), k));
        std::ofstream dec(res.out_dir + "/decisions.csv");
        dec << trace_->csv(names);
      }
    }
    if (o_.write_files && o_.plot) {
      // sequence.svg: the run's conversation (the first 200 events, without
      // the World Modeller's pose stream); `marca seqdiag` draws any window.
      std::ifstream in(res.out_dir + "/acl.log");
      std::stringstream text;
      text << in.rdbuf();
      seqdiag::Options so;
      so.exclude = {"(pose robot"};
      so.title = in_.scenario.name + ": acl.log";
      std::ofstream svg(res.out_dir + "/sequence.svg");
      svg << seqdiag::render_svg(seqdiag::select(seqdiag::parse_log(text.str()), so));
    }
    {
      std::ofstream js(res.out_dir + "/summary.json");
      js << format_summary_json(summary_);
    }
    if (o_.plot) render_trajectory(in_, summary_, res.out_dir, o_.quiet, "marca sim");
    res.summary = summary_;
  }

  const MissionOptions& o_;
  Inputs& in_;
  sim::DistanceField field_;
  std::unique_ptr<SimSide> sim_;
  std::unique_ptr<team::WorldFiles> world_;
  std::unique_ptr<team::Team> team_;
  std::unique_ptr<DecisionTrace> trace_;
  std::uint32_t plans_recorded_{0};
  bool guide_given_{false};
  std::array<std::uint64_t, 7> journal_seen_{};
  std::int64_t halted_ns_{0};
  MissionSummary summary_;
  FaultBook book_;
  Progress progress_;
  CaptureSink capture_;
  std::ofstream traj_;
  std::ofstream acl_;
  std::int64_t t0_ns_{0};
  std::int64_t end_sim_ns_{0};
  std::int64_t arrived_ns_{0};
  std::int64_t stopped_since_ns_{0};
  std::int64_t still_since_ns_{0};
  std::int64_t next_reset_ns_{0};
  std::uint64_t resets_asked_{0};
  std::string route_csv_;
  double localisation_sq_sum_m2_{0.0};
  std::uint32_t published_pose_seq_{0};  // real time: the last PublishedPose sampled
};

// ---------------------------------------------------------------------------
// Real time: the controller thread on the MonotonicClock with the RT setup,
// the simulator thread stepping 1 ms in real time, the BridgePort between.
// The trajectory's skill column comes from the simulator side here (the
// controller's own state belongs to its thread): "stopped" when a drive is
// not enabled, "joystick" when the person deflects the stick, "go-to-point"
// while the agents drive.

}  // namespace

void Mission::run_realtime(MissionResult& res) {
  sim_ = std::make_unique<SimSide>(in_, in_.scenario.seed);
  rt::MonotonicClock clock;
  BridgePort bridge;
  hal::canhal::CanHal hal(bridge, clock);
  controller::Controller ctl(hal, clock, controller_config(sim_->world));
  if (!attach_team(ctl, res)) return;
  team::Team& tm = *team_;
  std::atomic<bool> stop_ctl{false};
  std::atomic<bool> stop_sim{false};
  std::atomic<int> ctl_state{0};  // 0 starting, 1 running, 2 start failed
  std::string start_error;
  rt::RtSetupResult granted{};
  std::thread ctl_thread([&] {
    rt::RtSetupConfig rc;
    rc.fifo_priority = 80;
    granted =
        rt::apply_rt_setup(rc);  // refused parts are reported once; the run goes on without them
    const hal::LifecycleResult r = ctl.start();
    if (!r.ok) {
      start_error = std::string(r.reason);
      ctl_state.store(2, std::memory_order_release);
      return;
    }
    ctl_state.store(1, std::memory_order_release);
    (void)ctl.run(stop_ctl);
  });
  // The planner lane: its own thread, off the loop, every 10 ms.
  std::thread planner_thread([&] {
    rt::MonotonicClock pc;
    std::int64_t n = pc.now_ns();
    while (!stop_ctl.load(std::memory_order_acquire)) {
      n += 10 * kMsNs;
      (void)pc.sleep_until(n);
      if (ctl_state.load(std::memory_order_acquire) == 1) tm.step_planner(pc.now_ns());
    }
  });
  // The simulator thread is this one: 1 ms steps paced by the wall clock.
  rt::MonotonicClock sim_clock;
  const std::int64_t wall0 = sim_clock.now_ns();
  std::int64_t next = wall0;
  bool mission_started = false;
  std::int64_t end_ns = 0;
  std::vector<bool> froze(in_.scenario.faults.size(), false);
  std::int64_t next_row_ns = 0;
  const std::int64_t row_ns = std::max<std::int64_t>(kMsNs, to_ns(o_.trajectory_period_s));
  std::int64_t still_stopped_since = 0;
  bool bringup_timeout = false;
  FrameRecorder* rec = capture_.active() ? &capture_ : nullptr;
  while (true) {
    next += kMsNs;
    (void)sim_clock.sleep_until(next);
    sim_->step_ms();
    (void)bridge.pump(*sim_->controller_node, sim_->now_ns, rec);
    const int st = ctl_state.load(std::memory_order_acquire);
    if (st == 2) break;
    if (st == 1 && !mission_started) {
      mission_started = true;
      t0_ns_ = sim_->now_ns;
      sim_->schedule_faults(in_.scenario.faults, t0_ns_);
      end_ns = t0_ns_ + to_ns(in_.scenario.duration_s);
      next_row_ns = t0_ns_;
    }
    if (!mission_started) {
      if (sim_->now_ns > to_ns(30.0)) {
        bringup_timeout = true;  // start_error belongs to the controller thread until the join
        break;
      }
      continue;
    }
    const std::int64_t t = sim_->now_ns - t0_ns_;
    for (std::size_t i = 0; i < in_.scenario.faults.size(); ++i) {
      const sim::FaultInjection& f = in_.scenario.faults[i];
      if (f.kind == FaultKind::kControllerFreeze && !froze[i] && t >= to_ns(f.at_s)) {
        froze[i] = true;
        bridge.freeze_until(sim_clock.now_ns() + to_ns(f.duration_s > 0.0 ? f.duration_s : 1.0));
      }
    }
    const bool drives_stopped = drive_stopped_itself(sim_->devices);
    observe_sim(CtlView{});
    // The World Modeller's estimate, as the loop publishes it each cycle it is
    // localised (a seqlock: this thread may read it), against the true pose.
    {
      double x = 0.0;
      double y = 0.0;
      double th = 0.0;
      std::uint32_t seq = 0;
      if (tm.status().pose.read(x, y, th, seq) && seq != published_pose_seq_) {
        published_pose_seq_ = seq;
        sample_localisation(x, y, th);
      }
    }
    drain_acl(tm, to_s(t));  // the tap rings: one consumer, this thread
    const char* skill = "idle";
    const hal::JoystickState& js = sim_->devices.user_input().joystick();
    if (drives_stopped)
      skill = "stopped";
    else if (std::hypot(static_cast<double>(js.x), static_cast<double>(js.y)) > 0.05)
      skill = "joystick";
    else if (tm.status().driving.load(std::memory_order_acquire))
      skill = "agents";
    add_skill_time(summary_, skill, 0.001);
    if (sim_->now_ns >= next_row_ns) {
      write_row(skill, 0.0);
      next_row_ns += row_ns;
    }
    progress_.update(to_s(t), in_.scenario.duration_s, *sim_);
    const bool still = std::fabs(sim_->world.twist().vx_mps) < kStandstillMps;
    if (tm.status().done.load(std::memory_order_acquire) > 0 && still) {
      if (arrived_ns_ == 0) arrived_ns_ = sim_->now_ns;
      if (sim_->now_ns - arrived_ns_ >= to_ns(o_.settle_s)) {
        judge_arrival();
        break;
      }
    }
    // In real time nobody resets a latched stop: a stop that holds ends the run.
    if (drives_stopped && still) {
      if (still_stopped_since == 0) still_stopped_since = sim_->now_ns;
      if (sim_->now_ns - still_stopped_since >= to_ns(o_.stopped_end_s)) {
        summary_.stop_reason = "safety stop (drives not enabled)";
        break;
      }
    } else {
      still_stopped_since = 0;
    }
    if (sim_->now_ns >= end_ns) {
      summary_.stop_reason = "duration";
      break;
    }
  }
  end_sim_ns_ = sim_->now_ns;
  stop_ctl.store(true, std::memory_order_release);
  // The controller's stop() below polls the bus: keep the simulator stepping
  // until the controller thread is done running cycles.
  stop_sim.store(false);
  ctl_thread.join();
  planner_thread.join();
  progress_.end();
  if (ctl_state.load() == 2 || !mission_started) {
    res.exit_code = 1;
    res.error =
        "controller start failed: " +
        (bringup_timeout ? std::string("bring-up did not finish within 30 s") : start_error);
    return;
  }
  write_row("end", 0.0);
  summary_.cycles = ctl.executive().counters().cycles;
  summary_.safety_stops = ctl.safety().counters().stops;
  summary_.final_safety_reason = std::string(ctl.safety().reason());
  summary_.final_hal_reason = std::string(hal.reason());
  collect_team_figures(tm);  // the controller and planner threads have ended
  drain_acl(tm, to_s(sim_->now_ns - t0_ns_));
  for (FaultRecord& f : summary_.faults) {
    if (f.stopped && f.reaction.rfind("drives stopped", 0) != 0) continue;
    if (f.stopped && ctl.safety().counters().stops > 0 && f.reaction.empty())
      f.reaction = summary_.final_safety_reason;
  }
  const rt::TimingReport report = ctl.timing_report();
  summary_.timing_text = rt::format_rt_setup(granted) + "\n" + rt::format_text(report);
  summary_.timing_json = rt::format_json(report);
  // Deactivation polls the bus with the real clock: step the simulator meanwhile.
  std::atomic<bool> done{false};
  std::thread stepper([&] {
    std::int64_t n = sim_clock.now_ns();
    while (!done.load(std::memory_order_acquire)) {
      n += kMsNs;
      (void)sim_clock.sleep_until(n);
      sim_->step_ms();
      (void)bridge.pump(*sim_->controller_node, sim_->now_ns, nullptr);
    }
  });
  (void)ctl.stop();
  done.store(true, std::memory_order_release);
  stepper.join();
}

// ---------------------------------------------------------------------------

namespace {

std::string exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

std::string find_repo_subdir(const char* sub, const char* marker) {
  std::vector<fs::path> roots;
  const std::string e = exe_dir();
  if (!e.empty()) {
    fs::path p = e;
    for (int i = 0; i < 5 && !p.empty(); ++i) {
      roots.push_back(p);
      p = p.parent_path();
    }
  }
  roots.emplace_back(MARCA_SOURCE_DIR);
  for (const fs::path& r : roots) {
    const fs::path cand = r / sub;
    std::error_code ec;
    if (fs::exists(cand / marker, ec)) return cand.lexically_normal().string();
  }
  return {};
}

}  // namespace

std::string find_sim_dir() {
  return find_repo_subdir("sim", "scenarios/default.yaml");
}
std::string find_toolchain_dir() {
  return find_repo_subdir("toolchain", "plot_trajectory.gp");
}

MissionResult run_mission(const MissionOptions& options) {
  MissionResult res;
  Inputs in;
  if (!load_inputs(options, in, res.error)) {
    res.exit_code = 2;
    return res;
  }
  // --start or the caller's tweak may have moved the chair onto an obstacle.
  if (auto e = sim::check_start_clear_of_obstacles(in.scenario)) {
    res.exit_code = 2;
    res.error = e->message();
    return res;
  }
  try {
    Mission m(options, in);
    return m.run();
  } catch (const std::exception& e) {
    res.exit_code = 1;
    res.error = std::string("simulation failed: ") + e.what();
    return res;
  }
}

}  // namespace marca::simrun
