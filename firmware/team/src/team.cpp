// Team: wiring of the MARCA agents into the controller's agents slot (see the
// header for the order of work in one cycle).
#include "marca/team/team.hpp"

#include <algorithm>
#include <cmath>
#include <new>

#include "marca/agents/cas/ontology.hpp"

namespace marca::team {

namespace nav = agents::navigational;
namespace cas = agents::cas;

namespace {
constexpr std::string_view kNames[] = {"agenda",         "planner",      "world-modeller",
                                       "plan-sequencer", "navigational", "manipulation",
                                       "sentry",         "person"};
}  // namespace

namespace {
// Segments p-q and a-b cross (proper or touching).
bool crosses(const nav::Point2& p, const nav::Point2& q, const nav::Point2& a,
             const nav::Point2& b) noexcept {
  auto orient = [](const nav::Point2& o, const nav::Point2& u, const nav::Point2& v) {
    return (u.x_m - o.x_m) * (v.y_m - o.y_m) - (u.y_m - o.y_m) * (v.x_m - o.x_m);
  };
  const double d1 = orient(a, b, p);
  const double d2 = orient(a, b, q);
  const double d3 = orient(p, q, a);
  const double d4 = orient(p, q, b);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}
}  // namespace

namespace {
// Free distance from c along dir (up to 3 m) on the map, halved and clamped
// to [0.6 m, approach_m]; approach_m when there is no grid.
double side_room(const agents::world::GridView& g, const nav::Point2& c, const nav::Point2& dir,
                 double approach_m) noexcept {
  if (!g.valid()) return approach_m;
  constexpr double kStartM = 0.3;  // past the door's own frame
  double free_m = 3.0;
  for (double d = kStartM; d < 3.0; d += g.resolution_m) {
    std::uint32_t col = 0;
    std::uint32_t row = 0;
    if (!g.to_cell(c.x_m + dir.x_m * d, c.y_m + dir.y_m * d, col, row) || g.occupied(col, row)) {
      free_m = d;
      break;
    }
  }
  return std::clamp(free_m / 2.0, 0.6, approach_m);
}
}  // namespace

namespace {
// The approach distance nearest `want` (5 cm steps, within [0.6 m, most]) at
// which the chair fits, off the lethal band, and can turn from the heading it
// arrives on to face the door (before it), or from the door's normal on to
// the next point (after it).
double fitted_approach(const agents::planner::GridPlanner* cm, const nav::Point2& c,
                       const nav::Point2& dir, double want, double most, const nav::Point2& other,
                       bool before) noexcept {
  if (cm == nullptr || !cm->configured()) return want;
  // Before the door the axle faces the door (-dir); after it, it faces on along dir.
  const double facing = before ? std::atan2(-dir.y_m, -dir.x_m) : std::atan2(dir.y_m, dir.x_m);
  const auto fits = [&](double d) {
    const nav::Point2 p{c.x_m + dir.x_m * d, c.y_m + dir.y_m * d};
    if (cm->blocked_at(p.x_m, p.y_m)) return false;
    if (std::hypot(p.x_m - other.x_m, p.y_m - other.y_m) < 0.05)
      return cm->footprint_fits(p.x_m, p.y_m, facing);
    const double link = before ? std::atan2(p.y_m - other.y_m, p.x_m - other.x_m)
                               : std::atan2(other.y_m - p.y_m, other.x_m - p.x_m);
    return before ? cm->turn_fits(p.x_m, p.y_m, link, facing)
                  : cm->turn_fits(p.x_m, p.y_m, facing, link);
  };
  // Nearest first: want, want - 5 cm, want + 5 cm, ... A point where the turn
  // fits; else want itself unless it lies in the lethal band (the chair
  // squares up on the spot where a corridor's middle leaves it room, as it
  // always did); else -1.
  for (int k = 0; k < 30; ++k) {
    const double d = want + ((k % 2 == 0) ? -1.0 : 1.0) * 0.05 * ((k + 1) / 2);
    if (d < 0.6 || d > most) continue;
    if (fits(d)) return d;
  }
  const nav::Point2 w{c.x_m + dir.x_m * want, c.y_m + dir.y_m * want};
  return cm->blocked_at(w.x_m, w.y_m) ? -1.0 : want;  // < 0: the caller keeps the planner's turns
}
}  // namespace

void align_doors(Leg& leg, const agents::world::DoorTable& doors,
                 const agents::world::GridView& grid, double approach_m,
                 const agents::planner::GridPlanner* costmap) noexcept {
  std::array<nav::Point2, kLegPoints> out{};
  std::size_t n = 0;
  auto put = [&](const nav::Point2& p) {
    if (n < out.size()) out[n++] = p;
  };
  auto near = [](const nav::Point2& p, const nav::Point2& c, double r) {
    return std::hypot(p.x_m - c.x_m, p.y_m - c.y_m) < r;
  };
  bool skipping = false;
  nav::Point2 skip_centre{};
  double skip_radius = approach_m;
  for (std::size_t i = 0; i < leg.count; ++i) {
    const nav::Point2& p = leg.points[i];
    // Points the door's approach replaced (the leg's end always stays).
    if (skipping && near(p, skip_centre, skip_radius) && i + 1 < leg.count) continue;
    skipping = false;
    put(p);
    if (i + 1 >= leg.count) break;
    const nav::Point2& q = leg.points[i + 1];
    for (std::size_t d = 0; d < doors.size(); ++d) {
      const agents::world::Door* door = doors.get(static_cast<std::uint8_t>(d));
      const nav::Point2 a{door->x0_m, door->y0_m};
      const nav::Point2 b{door->x1_m, door->y1_m};
      const double len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
      if (len <= 0.0 || !crosses(p, q, a, b)) continue;
      const nav::Point2 c{(a.x_m + b.x_m) / 2.0, (a.y_m + b.y_m) / 2.0};
      nav::Point2 nrm{-(b.y_m - a.y_m) / len, (b.x_m - a.x_m) / len};
      if ((q.x_m - p.x_m) * nrm.x_m + (q.y_m - p.y_m) * nrm.y_m < 0.0) nrm = {-nrm.x_m, -nrm.y_m};
      // The approach point on each side sits at most halfway to the wall
      // facing the door (a corridor's centre line), where the chair can turn
      // on the spot.
      double before = side_room(grid, c, {-nrm.x_m, -nrm.y_m}, approach_m);
      double after = side_room(grid, c, nrm, approach_m);
      // Points already placed inside the approach go (never the leg's start).
      std::size_t keep = n;
      while (keep > 1 && near(out[keep - 1], c, before)) --keep;
      const nav::Point2 prev = out[keep - 1];
      // The point after the door: the leg's next point beyond the approach, or its end.
      nav::Point2 next = leg.points[leg.count - 1];
      for (std::size_t j = i + 1; j < leg.count; ++j) {
        if (!near(leg.points[j], c, after)) {
          next = leg.points[j];
          break;
        }
      }
      if (costmap != nullptr) {
        before = fitted_approach(costmap, c, {-nrm.x_m, -nrm.y_m}, before, approach_m, prev, true);
        after = fitted_approach(costmap, c, nrm, after, approach_m, next, false);
        // No room to square up to this door (a bin, a chair leg on its axis):
        // the planner's own path, whose turns were checked, crosses it.
        if (before < 0.0 || after < 0.0) break;
      }
      n = keep;
      put({c.x_m - nrm.x_m * before, c.y_m - nrm.y_m * before});
      put(c);
      put({c.x_m + nrm.x_m * after, c.y_m + nrm.y_m * after});
      skip_radius = after;
      skipping = true;
      skip_centre = c;
      break;  // one doorway per segment
    }
  }
  leg.points = out;
  leg.count = static_cast<std::uint8_t>(n);
}

Team::Ids Team::register_agents(TeamBus& bus) noexcept {
  Ids i{};
  // Registration cannot fail with seven fixed, distinct names on a bus of
  // eight; value_or keeps it noexcept and configure() checks the directory.
  i.agenda = bus.add_agent(kNames[0], kLoopLane).value_or(acl::AgentId{});
  i.planner = bus.add_agent(kNames[1], kPlannerLane).value_or(acl::AgentId{});
  i.wm = bus.add_agent(kNames[2], kLoopLane).value_or(acl::AgentId{});
  i.seq = bus.add_agent(kNames[3], kLoopLane).value_or(acl::AgentId{});
  i.nav = bus.add_agent(kNames[4], kLoopLane).value_or(acl::AgentId{});
  i.manip = bus.add_agent(kNames[5], kLoopLane).value_or(acl::AgentId{});
  i.sentry = bus.add_agent(kNames[6], kLoopLane).value_or(acl::AgentId{});
  i.person = bus.add_agent(kNames[7], kLoopLane).value_or(acl::AgentId{});
  bus.enable_tap(true);
  bus.seal();
  return i;
}

MapMemory map_memory(std::uint32_t width, std::uint32_t height, double resolution_m,
                     double cell_m) noexcept {
  agents::world::GridView g{};
  g.width = width;
  g.height = height;
  g.resolution_m = resolution_m;
  static const std::int8_t kCell = 0;
  g.cells = &kCell;  // only the size matters
  const agents::planner::PlanGridSize pg = agents::planner::plan_grid_size(g, cell_m);
  MapMemory m{};
  m.map_cells = g.size();
  m.plan_cells = pg.cells();
  m.bytes = m.plan_cells * agents::planner::kBytesPerPlanCell +
            m.map_cells * (agents::planner::kBytesPerMapCell + sizeof(float));
  return m;
}

namespace {
std::unique_ptr<agents::planner::PlannerBuffers> make_workspace(
    const agents::world::WorldModel& world, const TeamConfig& cfg) noexcept {
  auto ws = std::unique_ptr<agents::planner::PlannerBuffers>(new (std::nothrow)
                                                                 agents::planner::PlannerBuffers());
  if (ws == nullptr || !world.grid.valid() || world.grid.size() > cfg.max_map_cells) return ws;
  const agents::planner::PlanGridSize pg =
      agents::planner::plan_grid_size(world.grid, cfg.planner.costmap.cell_m);
  if (!ws->allocate(pg.cells(), world.grid.size(), std::max(world.grid.width, world.grid.height)))
    ws.reset();
  return ws;
}
std::size_t field_cells(const agents::world::WorldModel& world, const TeamConfig& cfg) noexcept {
  return world.grid.valid() && world.grid.size() <= cfg.max_map_cells ? world.grid.size() : 0U;
}
}  // namespace

Team::Team(agents::world::WorldModel& world, const TeamConfig& cfg) noexcept
    : world_(world),
      cfg_(cfg),
      bus_(new (std::nothrow) TeamBus()),
      port_(*bus_),
      ids_(register_agents(*bus_)),
      workspace_(make_workspace(world, cfg)),
      field_(new (std::nothrow) float[std::max<std::size_t>(1, field_cells(world, cfg))]),
      field_cells_(field_ != nullptr ? field_cells(world, cfg) : 0U),
      agenda_(port_, ids_.agenda, world.places, ids_.planner, cfg.agenda),
      wm_(port_, ids_.wm, world, std::span<float>(field_.get(), field_cells_), cfg.world_modeller),
      planner_(port_, ids_.planner, world,
               workspace_ != nullptr ? workspace_->view() : agents::planner::WorkspaceView{},
               ids_.wm, ids_.seq, ids_.manip, cfg.planner),
      seq_(port_, ids_.seq, ids_.nav, ids_.manip),
      nav_(port_, ids_.nav, ids_.wm, cfg.nav),
      manip_(port_, ids_.manip, world, manip_channel_, nullptr, cfg.manipulation),
      sentry_(port_, ids_.sentry, ids_.seq, cfg.sentry) {}

std::unique_ptr<Team> Team::make(agents::world::WorldModel& world, const TeamConfig& cfg) {
  return std::make_unique<Team>(world, cfg);
}

const char* Team::configure(const agents::world_modeller::Pose2& start) noexcept {
  if (bus_ == nullptr || field_ == nullptr) return "out of memory for the team";
  if (bus_->directory().size() != 8) return "agent registration failed";
  if (!world_.grid.valid()) return "no occupancy grid";
  if (world_.grid.size() > cfg_.max_map_cells) return "map larger than world.max_cells";
  if (workspace_ == nullptr) return "out of memory for the planner's workspace";
  if (!wm_.map_ready()) return "the World Modeller refused the map (localiser)";
  const agents::planner::GridStatus g = planner_.configure_grid();
  if (g != agents::planner::GridStatus::kOk) return "the Planner refused the grid";
  for (cas::CasAgent* a : all()) a->set_utc_offset_ms(cfg_.utc_offset_ms);
  planner_.set_utc_offset_ms(cfg_.utc_offset_ms);
  seq_.set_utc_offset_ms(cfg_.utc_offset_ms);
  planner_.set_plan_sink(this);  // legs before the plan (PlanSink)
  wm_.set_initial_pose(start);
  if (!wm_.add_pose_subscriber(ids_.nav)) return "pose subscriber table full";
  agents::navigational::FactorConfig fc = cfg_.factors;
  fc.map = &world_.grid;  // the O factor counts only what the map does not explain
  nav_.configure_factors(fc);
  const agents::planner::Footprint& fp = cfg_.planner.costmap.footprint;
  nav_.set_footprint(fp.front_m, fp.rear_m, fp.half_width_m);
  sentry_.set_person_preferences(cfg_.person);
  for (std::size_t i = 0; i < world_.places.size(); ++i) {
    const agents::world::Place* p = world_.places.get(static_cast<std::uint8_t>(i));
    if (p == nullptr || p->kind == agents::world::PlaceKind::kArea ||
        p->kind == agents::world::PlaceKind::kBuilding ||
        p->kind == agents::world::PlaceKind::kFloor) {
      continue;
    }
    if (!nav_.add_place(p->name.view(), static_cast<std::uint16_t>(i)))
      break;  // the human unit's label table is full
  }
  return nullptr;
}

// ---------------------------------------------------------------------------
// The loop lane

bool Team::plan(const controller::Pose2d& /*pose*/, const hal::SensorSnapshot& s,
                std::int64_t now_ns, controller::Twist& out) noexcept {
  ++counters_.cycles;
  now_ms_ = utc_ms(now_ns);
  human_in(s);
  drain_person_inbox();
  wm_.cycle(s, now_ms_);
  agenda_.cycle(now_ms_);
  take_legs();
  seq_.step(now_ms_);
  manip_.step(now_ms_);
  feed_path();
  const agents::world_modeller::PoseEstimate est = wm_.pose();
  const nav::Pose2 pose{est.pose.x_m, est.pose.y_m, est.pose.theta_rad};
  if (est.quality != agents::world_modeller::PoseQuality::kNotLocalised) {
    status_.pose.publish(est.pose.x_m, est.pose.y_m, est.pose.theta_rad);
  }
  const nav::NavTwist t = nav_.cycle(s, pose, sentry_.core().person_alerts(), now_ms_);
  collect_prompts();
  const agents::agenda::AgendaCounters& ac = agenda_.agenda_counters();
  status_.done.store(ac.done, std::memory_order_release);
  status_.failed.store(ac.failed, std::memory_order_release);
  status_.cancelled.store(ac.cancelled, std::memory_order_release);
  status_.driving.store(nav_.active_action() != cas::kNoTerm, std::memory_order_release);
  status_.blocked.store(seq_.blocked(), std::memory_order_release);
  if (nav_.active_action() == cas::kNoTerm) return false;
  out = controller::Twist{t.v_mps, t.omega_rad_s};
  return true;
}

controller::FilterVerdict Team::filter(const controller::Twist& wanted,
                                       const hal::SensorSnapshot& s, std::int64_t now_ns,
                                       bool stopped) noexcept {
  const agents::world_modeller::PoseEstimate est = wm_.pose();
  const agents::sentry::Pose pose{est.pose.x_m, est.pose.y_m, est.pose.theta_rad};
  const agents::sentry::Twist w{stopped ? 0.0 : wanted.v_mps, stopped ? 0.0 : wanted.omega_rad_s};
  verdict_ = sentry_.cycle(s, pose, w, now_ns, utc_ms(now_ns));
  controller::FilterVerdict f{};
  f.twist = {verdict_.command.v_mps, verdict_.command.omega_rad_s};
  f.reflex_stop = verdict_.stop;
  // The laser faults the Sentry owns latch a quick stop in the controller (the
  // other fault reflexes mirror causes the SafetyMonitor latches itself; an
  // obstacle or a predicted contact is a reflex stop, not a fault).
  // Before the first scan the laser is "stale" to the Sentry (nothing moves
  // without one: a reflex stop), but a fault only once it has delivered scans
  // and stopped, or never delivered one within kFirstScanLimitNs of the loop's
  // start (a laser that booted but does not scan).
  constexpr std::uint32_t kLatching =
      agents::sentry::kReflexLaserStale | agents::sentry::kReflexLaserStuck;
  constexpr std::int64_t kFirstScanLimitNs = 2'000'000'000;
  if (first_filter_ns_ < 0) first_filter_ns_ = now_ns;
  if (s.laser.stamp_ns != 0) seen_scan_ = true;
  const bool past_start_grace = seen_scan_ || now_ns - first_filter_ns_ > kFirstScanLimitNs;
  if (verdict_.quick_stop && (verdict_.reflexes & kLatching) != 0 && past_start_grace) {
    f.quick_stop = true;
    f.reason = (verdict_.reflexes & agents::sentry::kReflexLaserStale) != 0 ? "Sentry: laser stale"
                                                                            : "Sentry: laser stuck";
  }
  if (verdict_.stop) ++counters_.sentry_reflex_cycles;
  nav_.note_sentry_stop(verdict_.stop);
  if (seq_.blocked()) {
    // Stopped and blocked until every alert cleared and the person resumed.
    f.twist = controller::Twist{};
    ++counters_.blocked_cycles;
  }
  return f;
}

void Team::emit(hal::ActuatorCommand& cmd) noexcept {
  cmd.human = outbox_;
  outbox_.prompt_count = 0;
}

std::string_view Team::active_skill() const noexcept {
  const cas::SkillUnit* u = nav_.active_unit();
  return u == nullptr ? std::string_view{"idle"} : u->name();
}

// ---- the human channel

void Team::human_in(const hal::SensorSnapshot& s) noexcept {
  const hal::HumanInbox& in = s.human;
  for (std::size_t k = 0; k < in.reply_count && k < in.replies.size(); ++k)
    route_reply(in.replies[k]);
  for (std::size_t k = 0; k < in.command_count && k < in.commands.size(); ++k) {
    ++counters_.user_commands;
    if (in.commands[k].kind == hal::hmi::UserCommandKind::kResume && seq_.blocked()) send_resume();
    if (agenda_.on_user_command(in.commands[k]) != agents::agenda::CommandResult::kAccepted) {
      ++counters_.user_commands_refused;
    }
  }
}

void Team::send_resume() noexcept {
  acl::AclMessage& m = scratch_;
  m = acl::AclMessage{};
  m.performative = acl::Performative::kRequest;
  m.sender = ids_.person;
  (void)m.receivers.add(ids_.seq);
  acl::TermWriter w(m.content);
  (void)w.open();
  (void)w.symbol("resume");
  (void)w.close();
  if (w.finish() != acl::TermStatus::kOk) {
    ++counters_.resume_send_failed;
    return;
  }
  (void)m.conversation_id.assign("resume");
  if (!bus_->send(m).ok()) {
    ++counters_.resume_send_failed;
    return;
  }
  ++counters_.resumes_sent;
}

void Team::drain_person_inbox() noexcept {
  for (std::size_t k = 0; k < TeamBus::kDepth && bus_->receive(ids_.person, scratch_); ++k) {
    const std::string_view head = cas::head_of(scratch_.content.root());
    const bool about_resume = head == "resume" || head == "done" ||
                              cas::head_of(scratch_.content.root().child(0)) == "resume";
    if (scratch_.performative == acl::Performative::kAgree && about_resume) {
      ++counters_.resumes_agreed;
    } else if (scratch_.performative == acl::Performative::kRefuse && about_resume) {
      ++counters_.resumes_refused;
    } else if (scratch_.performative != acl::Performative::kInform || !about_resume) {
      ++counters_.person_inbox_other;
    }
  }
}

void Team::route_reply(const hal::hmi::Reply& r) noexcept {
  ++counters_.replies;
  for (const WirePrompt& w : wire_) {
    if (w.owner == PromptOwner::kNone || w.wire_seq != r.prompt_seq) continue;
    hal::hmi::Reply local = r;
    local.prompt_seq = w.local_seq;
    switch (w.owner) {
      case PromptOwner::kNavigational:
        nav_.on_hmi_reply(local);
        return;
      case PromptOwner::kManipulation:
        if (!manip_channel_.replies.try_push(local)) ++counters_.replies_unmatched;
        return;
      case PromptOwner::kAgenda:  // an info prompt seen: nothing to do
      case PromptOwner::kNone:
        return;
    }
  }
  ++counters_.replies_unmatched;
}

void Team::queue_prompt(PromptOwner owner, const hal::hmi::Prompt& p) noexcept {
  hal::hmi::Prompt wire = p;
  if (p.kind == hal::hmi::PromptKind::kCancelPrompt) {
    // A withdrawal names the seq of the prompt it withdraws: translate it.
    bool found = false;
    for (const WirePrompt& w : wire_) {
      if (w.owner == owner && w.local_seq == p.param) {
        wire.param = w.wire_seq;
        found = true;
        break;
      }
    }
    if (!found) return;  // never sent on the wire: nothing to withdraw
  }
  wire_seq_ = static_cast<std::uint16_t>(wire_seq_ + 1U);
  wire.seq = wire_seq_;
  if (!outbox_.push(wire)) {
    ++counters_.prompts_dropped;
    return;
  }
  wire_[wire_next_] = WirePrompt{owner, wire.seq, p.seq};
  wire_next_ = (wire_next_ + 1U) % wire_.size();
  ++counters_.prompts;
}

void Team::collect_prompts() noexcept {
  hal::CanFrame f{};
  for (std::size_t k = 0; k < nav::kHmiOutbox && nav_.pop_hmi_frame(f); ++k) {
    hal::hmi::Prompt p{};
    if (hal::hmi::parse_prompt(f, hal::hmi::kNodeModule, p) != hal::hmi::Reject::kNone) {
      ++counters_.bad_prompt_frames;
      continue;
    }
    queue_prompt(PromptOwner::kNavigational, p);
  }
  hal::hmi::Prompt p{};
  for (std::size_t k = 0; k < 8 && manip_channel_.prompts.try_pop(p); ++k)
    queue_prompt(PromptOwner::kManipulation, p);
  for (std::size_t k = 0; k < agents::agenda::kPromptQueue && agenda_.pop_prompt(p); ++k) {
    queue_prompt(PromptOwner::kAgenda, p);
  }
}

// ---- grid legs from the planner lane to the Navigational Agent

void Team::take_legs() noexcept {
  // The newest plan's legs replace the old ones (an older plan still in the
  // ring was superseded before the loop saw it).
  for (std::size_t k = 0; k < plans_ring_.capacity() && plans_ring_.try_pop(incoming_); ++k) {
    counters_.legs_received += static_cast<std::uint32_t>(incoming_.count);
    leg_count_ = std::min(incoming_.count, legs_.size());
    for (std::size_t i = 0; i < leg_count_; ++i) legs_[i] = incoming_.legs[i];
    fed_step_ = cas::kNoTerm;
  }
}

void Team::feed_path() noexcept {
  const cas::TermRef step = seq_.current_step();
  if (step == fed_step_ || step == cas::kNoTerm) return;
  // A step of a plan the loop has just heard of: its legs were pushed before
  // the plan's request was sent (PlanSink), so they are in the ring now.
  take_legs();
  fed_step_ = step;
  const acl::TermView t = seq_.skb().terms().view(step);
  if (cas::action_kind(t) != cas::ActionKind::kGoTo) return;
  const Leg* leg = leg_for(t.child(1).text());  // (go-to <place>)
  if (leg == nullptr) {
    ++counters_.steps_without_leg;
    return;
  }
  if (nav_.set_planned_path(std::span<const nav::Point2>(leg->points.data(), leg->count),
                            leg->place_pose)) {
    ++counters_.paths_set;
  }
}

// ---------------------------------------------------------------------------
// The planner lane

void Team::step_planner(std::int64_t now_ns) noexcept {
  planner_.step(utc_ms(now_ns));
}

bool Team::on_plan(const agents::planner::Plan& p) noexcept {
  outgoing_.count = 0;
  for (std::size_t k = 0; k < p.count; ++k) {
    const agents::planner::PlanStep& s = p.steps[k];
    if (s.kind != cas::ActionKind::kGoTo || s.path.count == 0) continue;
    Leg& leg = outgoing_.legs[outgoing_.count];
    leg = Leg{};
    const agents::world::Place* place = world_.places.get(s.place);
    if (place == nullptr || !leg.place.assign(place->name.view())) continue;
    leg.place_pose = nav::Point2{place->x_m, place->y_m};
    for (std::size_t i = 0; i < s.path.count && i < leg.points.size(); ++i) {
      leg.points[i] = nav::Point2{s.path.points[i].x_m, s.path.points[i].y_m};
    }
    leg.count = s.path.count;
    align_doors(leg, world_.doors, world_.grid, cfg_.door_approach_m, &planner_.grid());
    ++outgoing_.count;
  }
  if (!plans_ring_.try_push(outgoing_)) {
    ++counters_.plans_refused;
    return false;
  }
  return true;
}

}  // namespace marca::team
