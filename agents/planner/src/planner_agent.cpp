// Planner Agent: the stages of one task (locate the robot, learn unknown door
// states on the candidate routes, maybe ask the person, refine, execute) run in
// advance() after each CAS step, so SKB changes never happen inside a callback
// of a half-processed message.
#include "marca/agents/planner/planner_agent.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace marca::agents::planner {
namespace {
using acl::TermView;
using acl::TermWriter;
using cas::kNoTerm;
using cas::TermRef;
using world::DoorState;
using world::kNoIndex;

DoorState parse_state(std::string_view s) noexcept {
  if (s == "open") return DoorState::kOpen;
  if (s == "closed") return DoorState::kClosed;
  if (s == "locked") return DoorState::kLocked;
  return DoorState::kUnknown;
}
}  // namespace

std::string_view to_string(PlannerStage s) noexcept {
  switch (s) {
    case PlannerStage::kIdle:
      return "idle";
    case PlannerStage::kLocate:
      return "locate";
    case PlannerStage::kDoors:
      return "doors";
    case PlannerStage::kConfirm:
      return "confirm";
    case PlannerStage::kExecuting:
      return "executing";
  }
  return "?";
}

PlannerAgent::PlannerAgent(cas::MessagePort& port, acl::AgentId me, const world::WorldModel& world,
                           WorkspaceView workspace, acl::AgentId world_modeller,
                           acl::AgentId sequencer, acl::AgentId person_agent,
                           const PlannerConfig& cfg) noexcept
    : CasAgent(port, me), world_(world), cfg_(cfg), grid_(workspace) {
  (void)add_capability("plan");
  (void)believe_capable(sequencer, "execute-plan");
  (void)believe_capable(person_agent, "confirm-route");
  (void)believe_capable(world_modeller, "pose", true);
  (void)believe_capable(world_modeller, "door-state", true);
  graph_.build(world.places, world.doors);
  for (std::size_t d = 0; d < world.doors.size(); ++d) {
    door_state_[d] = world.doors.get(static_cast<std::uint8_t>(d))->state;
  }
  door_query_.fill(kNoTerm);
  TermWriter w(robot_);
  (void)w.symbol("robot");
  (void)w.finish();
}

GridStatus PlannerAgent::configure_grid() noexcept {
  const GridStatus g = grid_.configure(world_.grid, cfg_.costmap);
  if (g != GridStatus::kOk) return g;
  // Every doorway stays passable along its normal through the centre (the
  // inflation by the chair's radius may close a narrow one on the grid).
  for (std::size_t d = 0; d < world_.doors.size(); ++d) {
    const world::Door* door = world_.doors.get(static_cast<std::uint8_t>(d));
    const double len = std::hypot(door->x1_m - door->x0_m, door->y1_m - door->y0_m);
    if (len <= 0.0) continue;
    const double cx = (door->x0_m + door->x1_m) / 2.0;
    const double cy = (door->y0_m + door->y1_m) / 2.0;
    const double nx = -(door->y1_m - door->y0_m) / len;
    const double ny = (door->x1_m - door->x0_m) / len;
    const double reach = cfg_.costmap.footprint.circumscribed_m() + cfg_.door_channel_extra_m;
    (void)grid_.carve(cx - nx * reach, cy - ny * reach, cx + nx * reach, cy + ny * reach);
  }
  return g;
}

std::string_view PlannerAgent::place_name(std::uint8_t i) const noexcept {
  const world::Place* p = world_.places.get(i);
  return p != nullptr ? p->name.view() : std::string_view{};
}

cas::RequestDecision PlannerAgent::decide(acl::AgentId from, TermView a) noexcept {
  if (task_ != kNoTerm) return {cas::Decision::kReject, "busy with another goal"};
  return CasAgent::decide(from, a);
}

void PlannerAgent::intention_adopted(TermRef a) noexcept {
  const TermView t = skb().terms().view(a);
  if (cas::action_kind(t) != cas::ActionKind::kPlan) {
    CasAgent::intention_adopted(a);
    return;
  }
  ++counters_.tasks;
  task_ = a;
  grid_.clear_marks();      // what blocked the last task's way is judged again
  forget_robot_position();  // an answer that came after a cancel is stale now
  replans_ = 0;
  extra_cost_.fill(0.0);
  last_failure_.clear();
  // Goal: (plan (go-to P)) or (plan (at robot P)).
  const TermView g = t.child(1);
  const TermView place = cas::action_kind(g) == cas::ActionKind::kGoTo ? g.child(1) : g.child(2);
  goal_ = world_.places.find(place.text());
  if (goal_ == kNoIndex) {
    fail("goal is not a place of the world model");
    return;
  }
  stage_ = PlannerStage::kLocate;
}

void PlannerAgent::step(std::int64_t now_ms) noexcept {
  CasAgent::step(now_ms);
  advance();
}

void PlannerAgent::advance() noexcept {
  // Bounded: each stage either waits or moves forward; at most one pass each.
  for (std::size_t k = 0; k < 4; ++k) {
    const PlannerStage before = stage_;
    switch (stage_) {
      case PlannerStage::kIdle:
      case PlannerStage::kExecuting:
        return;
      case PlannerStage::kLocate:
        locate();
        break;
      case PlannerStage::kDoors:
        doors();
        break;
      case PlannerStage::kConfirm:
        if (!confirm_answered_) return;
        confirm_ = kNoTerm;
        if (confirm_unknown_) {
          confirm_unknown_ = false;
          if (confirm_yes_) {
            execute(pending_);
          } else {
            ++counters_.unknown_declined;
            fail("the only route crosses unmapped space and the person declined it");
          }
          break;
        }
        if (!confirm_yes_) ++counters_.proposals_declined;
        build(confirm_yes_ ? best_ : second_, confirm_yes_ ? &second_ : &best_);
        break;
    }
    if (stage_ == before) return;
  }
}

void PlannerAgent::locate() noexcept {
  // (at robot P) if someone told us; else the metric (pose robot x y phi) from
  // the World Modeller, mapped to the nearest place. The CAS ontology takes
  // (pose robot) as a query pattern, not (at robot).
  const TermView at = bridge().believed("at", robot_.root());
  std::uint8_t found = kNoIndex;
  bool known = false;
  start_pose_known_ = false;
  if (at.valid()) {
    known = true;
    found = world_.places.find(at.child(2).text());
  } else if (const TermView pose = bridge().believed("pose", robot_.root()); pose.valid()) {
    known = true;
    start_x_m_ = cas::number_of(pose.child(2)).value_or(0.0);
    start_y_m_ = cas::number_of(pose.child(3)).value_or(0.0);
    start_pose_known_ = true;  // the first leg starts where the chair is, not at the place's pose
    found = nearest_place(start_x_m_, start_y_m_);
  }
  if (known) {
    forget_robot_position();
    if (found == kNoIndex) {
      fail("robot is at no place the world model knows");
      return;
    }
    start_ = found;
    locate_query_ = kNoTerm;
    query_rounds_ = 0;
    stage_ = PlannerStage::kDoors;
    return;
  }
  if (locate_failed_) {
    locate_failed_ = false;
    fail("robot position unknown");
    return;
  }
  if (locate_query_ != kNoTerm) return;  // waiting for the World Modeller
  cas::TermSlot q;
  TermWriter w(q);
  (void)cas::write_query(w, "pose", robot_.root());
  if (w.finish() != acl::TermStatus::kOk) {
    fail("cannot write the position query");
    return;
  }
  locate_query_ = want_to_know(q.root());
  if (locate_query_ == kNoTerm) fail("cannot ask where the robot is");
}

std::uint8_t PlannerAgent::nearest_place(double x_m, double y_m) const noexcept {
  std::uint8_t best = kNoIndex;
  double best_d2 = 0.0;
  for (std::size_t i = 0; i < world_.places.size(); ++i) {
    const world::Place* p = world_.places.get(static_cast<std::uint8_t>(i));
    // Doorways and abstract places are not where a trip starts.
    if (p->kind == world::PlaceKind::kBuilding || p->kind == world::PlaceKind::kFloor ||
        p->kind == world::PlaceKind::kDoor) {
      continue;
    }
    const double d2 = (p->x_m - x_m) * (p->x_m - x_m) + (p->y_m - y_m) * (p->y_m - y_m);
    if (best == kNoIndex || d2 < best_d2) {
      best = static_cast<std::uint8_t>(i);
      best_d2 = d2;
    }
  }
  return best;
}

void PlannerAgent::forget_robot_position() noexcept {
  // Where the robot was is stale at once: the next plan asks again.
  for (std::string_view head : {std::string_view{"at"}, std::string_view{"pose"}}) {
    const TermView b = bridge().believed(head, robot_.root());
    if (b.valid()) (void)skb().forget(skb().terms().find(b));
  }
}

void PlannerAgent::doors() noexcept {
  // Collect the answers that arrived.
  bool waiting = false;
  for (std::size_t d = 0; d < world_.doors.size(); ++d) {
    if (asked_[d] != Ask::kPending) continue;
    const world::Door* door = world_.doors.get(static_cast<std::uint8_t>(d));
    cas::TermSlot name;
    TermWriter w(name);
    (void)w.string(door->name.view());
    (void)w.finish();
    const TermView b = bridge().believed("door-state", name.root());
    if (b.valid()) {
      door_state_[d] = parse_state(b.child(2).text());
      asked_[d] = Ask::kAnswered;
      door_query_[d] = kNoTerm;
      // The planner's table keeps it; the SKB need not (it is bounded).
      (void)skb().forget(skb().terms().find(b));
    } else if (door_query_[d] == kNoTerm) {
      asked_[d] = Ask::kAnswered;  // query failed: plan with it unknown
    } else {
      waiting = true;
    }
  }
  if (waiting) return;

  const RouteStatus s =
      graph_.best_two(start_, goal_, door_state_, cfg_.costs, best_, second_, &extra_cost_);
  if (s != RouteStatus::kOk) {
    fail(to_string(s));
    return;
  }
  // Ask about the unknown doors of both candidates, a bounded number of rounds.
  std::size_t asked_now = 0;
  if (query_rounds_ < cfg_.max_query_rounds) {
    for (const Route* r : {&best_, &second_}) {
      for (std::size_t k = 1; k < r->count && asked_now < kMaxDoorQueries; ++k) {
        const std::uint8_t d = r->doors[k];
        if (d == kNoIndex || door_state_[d] != DoorState::kUnknown || asked_[d] != Ask::kNo)
          continue;
        cas::TermSlot q;
        TermWriter w(q);
        (void)w.open();
        (void)w.symbol("door-state");
        (void)w.string(world_.doors.get(d)->name.view());
        (void)w.close();
        if (w.finish() != acl::TermStatus::kOk) continue;
        door_query_[d] = want_to_know(q.root());
        asked_[d] = door_query_[d] == kNoTerm ? Ask::kAnswered : Ask::kPending;
        if (door_query_[d] != kNoTerm) {
          ++asked_now;
          ++counters_.door_queries;
        }
      }
    }
  }
  if (asked_now > 0) {
    ++query_rounds_;
    return;  // recompute once they are answered
  }
  choose();
}

void PlannerAgent::choose() noexcept {
  const bool close = second_.valid() && second_.cost <= best_.cost * (1.0 + cfg_.propose_within);
  if (cfg_.interactive && close) {
    // (confirm-route P1 ... Pn) of the best route; "no" takes the second.
    cas::TermSlot t;
    TermWriter w(t);
    (void)w.open();
    (void)w.symbol("confirm-route");
    for (std::size_t k = 0; k < best_.count; ++k) (void)w.string(place_name(best_.places[k]));
    (void)w.close();
    if (w.finish() == acl::TermStatus::kOk) {
      confirm_answered_ = false;
      confirm_ = desire(t.root());
      if (confirm_ != kNoTerm) {
        ++counters_.proposals;
        stage_ = PlannerStage::kConfirm;
        return;
      }
    }
  }
  build(best_, second_.valid() ? &second_ : nullptr);
}

bool PlannerAgent::make_plan(const Route& r, Plan& out, bool compact) noexcept {
  out = Plan{};
  out.route = r;
  const auto push = [&](cas::ActionKind kind, std::uint8_t place, std::uint8_t door) {
    if (out.count >= kMaxPlanSteps) return false;
    PlanStep& s = out.steps[out.count++];
    s = PlanStep{};
    s.kind = kind;
    s.place = place;
    s.door = door;
    return true;
  };
  for (std::size_t k = 1; k < r.count; ++k) {
    const std::uint8_t d = r.doors[k];
    bool open = false;
    if (d != kNoIndex) {
      const Passage p = passage_of(*world_.doors.get(d), door_state_[d]);
      open = p == Passage::kOpener || p == Passage::kPerson;
    }
    const bool last = k + 1 == r.count;
    if (open) {
      // Compact plans go straight to the near side of the door.
      if (compact && k > 1 && !push(cas::ActionKind::kGoTo, r.places[k - 1], kNoIndex))
        return false;
      if (!push(cas::ActionKind::kOpenDoor, kNoIndex, d)) return false;
    }
    if ((!compact || last) && !push(cas::ActionKind::kGoTo, r.places[k], kNoIndex)) return false;
  }
  if (r.count == 1 && !push(cas::ActionKind::kGoTo, r.places[0], kNoIndex)) return false;
  return true;
}

bool PlannerAgent::write_plan(const Plan& p, cas::TermSlot& out) const noexcept {
  TermWriter w(out);
  (void)w.open();
  (void)w.symbol("execute-plan");
  for (std::size_t k = 0; k < p.count; ++k) {
    const PlanStep& s = p.steps[k];
    if (s.kind == cas::ActionKind::kOpenDoor) {
      (void)cas::write_open_door(w, world_.doors.get(s.door)->name.view());
    } else {
      (void)cas::write_go_to(w, place_name(s.place));
    }
  }
  (void)w.close();
  return w.finish() == acl::TermStatus::kOk;
}

void PlannerAgent::build(const Route& first, const Route* fallback) noexcept {
  for (const Route* r : {&first, fallback}) {
    if (r == nullptr || !r->valid()) continue;
    bool ok = make_plan(*r, scratch_, false) && write_plan(scratch_, term_);
    if (!ok) ok = make_plan(*r, scratch_, true) && write_plan(scratch_, term_);
    if (!ok) {
      last_failure_.clear();
      (void)last_failure_.assign("plan longer than a message holds");
      continue;
    }
    // Refine every go-to leg on the grid (skipped when there is no grid).
    scratch_.refined = grid_.configured();
    const world::Place* start = world_.places.get(r->places[0]);
    double fx = start_pose_known_ ? start_x_m_ : start->x_m;
    double fy = start_pose_known_ ? start_y_m_ : start->y_m;
    std::size_t j = 0;     // route index of the step's place
    bool unknown = false;  // a leg crosses unknown space
    for (std::size_t k = 0; k < scratch_.count && scratch_.refined; ++k) {
      PlanStep& s = scratch_.steps[k];
      if (s.kind != cas::ActionKind::kGoTo) continue;
      while (j < r->count && r->places[j] != s.place) ++j;
      double tx = 0.0;
      double ty = 0.0;
      transit_point(*r, j, tx, ty);
      GridStatus g = grid_.plan(fx, fy, tx, ty, s.path);
      if (g == GridStatus::kNoPath && cfg_.ask_through_unknown) {
        // Nothing through mapped space: is there a way through unknown cells?
        GridPath through{};
        if (grid_.plan(fx, fy, tx, ty, through, true) == GridStatus::kOk &&
            through.through_unknown) {
          s.path = through;
          unknown = true;
          g = GridStatus::kOk;
        }
      }
      if (g != GridStatus::kOk) {
        ++counters_.grid_failures;
        grid_failure(g, fx, fy, tx, ty);
        ok = false;
        break;
      }
      fx = tx;
      fy = ty;
    }
    if (!ok) continue;
    if (unknown) {
      if (ask_unknown(*r)) return;
      fail("the only route crosses unmapped space and nobody could ask the person");
      return;
    }
    execute(scratch_);
    return;
  }
  fail(last_failure_.empty() ? std::string_view{"no executable route"} : last_failure_.view());
}

void PlannerAgent::grid_failure(GridStatus g, double from_x, double from_y, double to_x,
                                double to_y) noexcept {
  char text[96];
  switch (g) {
    case GridStatus::kNoTurnRoom:
      std::snprintf(text, sizeof text, "no room to turn the %.2f x %.2f m chair at (%.1f, %.1f)",
                    cfg_.costmap.footprint.front_m + cfg_.costmap.footprint.rear_m,
                    2.0 * cfg_.costmap.footprint.half_width_m, grid_.turn_x_m(), grid_.turn_y_m());
      break;
    case GridStatus::kNoPath:
      std::snprintf(text, sizeof text, "no grid path from (%.1f, %.1f) to (%.1f, %.1f) %.2f m wide",
                    from_x, from_y, to_x, to_y, 2.0 * cfg_.costmap.inscribed_m());
      break;
    default:
      std::snprintf(text, sizeof text, "%.*s (%.1f, %.1f)", static_cast<int>(to_string(g).size()),
                    to_string(g).data(), to_x, to_y);
      break;
  }
  last_failure_.clear();
  (void)last_failure_.assign(std::string_view{text}.substr(0, last_failure_.kCapacity));
}

bool PlannerAgent::ask_unknown(const Route& r) noexcept {
  // (confirm-route P1 ... Pn) of the route through unknown space: "yes" runs it.
  cas::TermSlot t;
  TermWriter w(t);
  (void)w.open();
  (void)w.symbol("confirm-route");
  for (std::size_t k = 0; k < r.count; ++k) (void)w.string(place_name(r.places[k]));
  (void)w.close();
  if (w.finish() != acl::TermStatus::kOk) return false;
  pending_ = scratch_;
  confirm_answered_ = false;
  confirm_unknown_ = true;
  confirm_ = desire(t.root());
  if (confirm_ == kNoTerm) {
    confirm_unknown_ = false;
    return false;
  }
  ++counters_.unknown_asks;
  stage_ = PlannerStage::kConfirm;
  return true;
}

void PlannerAgent::execute(const Plan& p) noexcept {
  plan_ = p;
  // The legs go out before the request that lets a step start (PlanSink).
  if (sink_ != nullptr && !sink_->on_plan(plan_)) {
    fail("the plan's grid legs could not be handed on");
    return;
  }
  exec_ = adopt_subgoal(task_, term_.root());
  if (exec_ == kNoTerm) {
    fail("cannot hold the plan");
    return;
  }
  ++counters_.plans_made;
  stage_ = PlannerStage::kExecuting;
}

void PlannerAgent::transit_point(const Route& r, std::size_t j, double& x_m,
                                 double& y_m) const noexcept {
  const world::Place* b = j < r.count ? world_.places.get(r.places[j]) : nullptr;
  if (b == nullptr) return;
  x_m = b->x_m;
  y_m = b->y_m;
  // A corridor on the way is passed, not visited: its leg ends on the
  // corridor's axis (through its pose, along its heading) abreast of the next
  // door, or of the next place when a link joins them. Its pose may lie
  // metres beyond the turn, where a chair longer than the corridor is wide
  // could not turn back.
  if (b->kind != world::PlaceKind::kCorridor || j + 1 >= r.count) return;
  double nx = 0.0;
  double ny = 0.0;
  const world::Door* d = world_.doors.get(r.doors[j + 1]);
  const world::Place* n = world_.places.get(r.places[j + 1]);
  if (d != nullptr && (d->x0_m != d->x1_m || d->y0_m != d->y1_m)) {  // a door drawn on the map
    nx = (d->x0_m + d->x1_m) / 2.0;
    ny = (d->y0_m + d->y1_m) / 2.0;
  } else if (n != nullptr) {
    nx = n->x_m;
    ny = n->y_m;
  } else {
    return;
  }
  const double ux = std::cos(b->theta_rad);
  const double uy = std::sin(b->theta_rad);
  const double along = (nx - b->x_m) * ux + (ny - b->y_m) * uy;
  x_m = b->x_m + along * ux;
  y_m = b->y_m + along * uy;
}

void PlannerAgent::fail(std::string_view why) noexcept {
  ++counters_.failures;
  const TermRef t = task_;
  // The CAS keeps the reason as a view until the failure is sent: it must
  // outlive this call, so it lives in a member.
  fail_text_.clear();
  (void)fail_text_.assign(why.substr(0, fail_text_.kCapacity));
  cleanup();
  stage_ = PlannerStage::kIdle;
  if (t != kNoTerm) fail_intention(t, fail_text_.view());
}

void PlannerAgent::cleanup() noexcept {
  confirm_unknown_ = false;
  if (confirm_ != kNoTerm) {
    const TermRef c = confirm_;
    confirm_ = kNoTerm;
    (void)drop_desire(c);  // cancel to whoever was asking the person
  }
  for (std::size_t d = 0; d < world::kMaxDoors; ++d) {
    if (door_query_[d] != kNoTerm) (void)skb().retract(cas::D(id()).done_eval(door_query_[d]));
    door_query_[d] = kNoTerm;
    asked_[d] = Ask::kNo;
  }
  if (locate_query_ != kNoTerm) (void)skb().retract(cas::D(id()).done_eval(locate_query_));
  locate_query_ = kNoTerm;
  forget_robot_position();
  exec_ = kNoTerm;
  task_ = kNoTerm;
}

void PlannerAgent::intention_dropped(TermRef a) noexcept {
  CasAgent::intention_dropped(a);  // drops the execution subgoal: cancel to the Sequencer
  if (a == task_) {
    if (stage_ != PlannerStage::kIdle && stage_ != PlannerStage::kExecuting) ++counters_.cancelled;
    cleanup();
    stage_ = PlannerStage::kIdle;
  }
}

void PlannerAgent::desire_failed(TermRef a, acl::AgentId by, std::string_view why) noexcept {
  if (a == confirm_) {
    // "No" (or nobody could ask): take the other route.
    confirm_yes_ = false;
    confirm_answered_ = true;
    confirm_ = kNoTerm;
    (void)drop_desire(a);
    return;
  }
  if (a == exec_ && task_ != kNoTerm && replans_ < cfg_.max_replans) {
    ++replans_;
    ++counters_.replans;
    last_failure_.clear();
    (void)last_failure_.assign(why.substr(0, last_failure_.kCapacity));
    // Something the map does not have blocked the way: the replan goes round it.
    if (const std::size_t at = why.rfind("at ("); at != std::string_view::npos) {
      char text[48] = {};
      const std::string_view tail = why.substr(at, sizeof text - 1);
      std::copy(tail.begin(), tail.end(), text);
      double mark_x = 0.0;
      double mark_y = 0.0;
      if (std::sscanf(text, "at (%lf, %lf)", &mark_x, &mark_y) == 2 &&
          grid_.mark_blocked(mark_x, mark_y, cfg_.blocked_mark_radius_m)) {
        ++counters_.blocked_marks;
      }
    }
    // Make the failed route dearer and learn its doors again, then start over
    // from where the robot is now.
    for (std::size_t k = 1; k < plan_.route.count; ++k) {
      const std::size_t e = graph_.edge_between(plan_.route.places[k - 1], plan_.route.places[k],
                                                plan_.route.doors[k]);
      if (e < kMaxEdges) extra_cost_[e] += cfg_.failed_route_penalty_m;
      const std::uint8_t d = plan_.route.doors[k];
      if (d != kNoIndex) {
        door_state_[d] = DoorState::kUnknown;
        asked_[d] = Ask::kNo;
      }
    }
    exec_ = kNoTerm;
    (void)drop_desire(a);  // no cancel follows: the Sequencer already failed it
    forget_robot_position();
    stage_ = PlannerStage::kLocate;
    return;
  }
  if (a == exec_) {
    exec_ = kNoTerm;
    ++counters_.failures;
  }
  fail_text_.clear();
  (void)fail_text_.assign(why.substr(0, fail_text_.kCapacity));  // outlives the message
  CasAgent::desire_failed(a, by, fail_text_.view());  // the task fails upwards to the Agenda
}

void PlannerAgent::on_desire_achieved(TermRef a, acl::AgentId) noexcept {
  if (a == confirm_) {
    confirm_yes_ = true;
    confirm_answered_ = true;
  }
}

void PlannerAgent::query_failed(TermRef beta) noexcept {
  CasAgent::query_failed(beta);
  if (beta == locate_query_) {
    locate_query_ = kNoTerm;
    locate_failed_ = true;
  }
  for (std::size_t d = 0; d < world::kMaxDoors; ++d) {
    if (door_query_[d] == beta) door_query_[d] = kNoTerm;
  }
}

}  // namespace marca::agents::planner
