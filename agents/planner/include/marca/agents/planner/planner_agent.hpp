// Planner Agent (lane 1, off the RT loop): plans (plan (go-to P)) hierarchically
// — a route over the places graph, each leg refined into grid waypoints — asks
// the World Modeller for what it lacks (where the robot is, unknown door states),
// proposes the route to the person when the two best are close, and has the
// Plan Sequencer execute (execute-plan A1 ... An). Replans a bounded number of
// times on failure; a cancel from the Agenda cancels the execution down the
// chain. All buffers inline or caller-owned; docs/planner.md.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "marca/acl/text.hpp"
#include "marca/agents/cas/agent.hpp"
#include "marca/agents/planner/grid_astar.hpp"
#include "marca/agents/planner/route_graph.hpp"

namespace marca::agents::planner {

inline constexpr std::size_t kMaxPlanSteps = 8;
inline constexpr std::size_t kMaxDoorQueries = 4;  // door-state queries in flight at once

struct PlanStep {
  cas::ActionKind kind{cas::ActionKind::kGoTo};  // kGoTo or kOpenDoor
  std::uint8_t place{world::kNoIndex};           // kGoTo: destination place
  std::uint8_t door{world::kNoIndex};            // kOpenDoor: the door
  GridPath path{};                               // kGoTo: waypoints of the leg (empty: no grid)
};

struct Plan {
  std::array<PlanStep, kMaxPlanSteps> steps{};
  std::uint8_t count{0};
  Route route{};
  bool refined{false};  // legs carry grid waypoints
};

struct PlannerConfig {
  RouteCosts costs{};
  // The costmap and the footprint (grid_astar.hpp): lethal within the chair's
  // half width plus a margin, a cost out to the inflation radius, turns checked.
  CostmapConfig costmap{};
  double door_channel_extra_m{
      0.2};  // the carved channel runs this far beyond the circumscribed radius
  // No route keeps to mapped space: plan through unknown cells and ask the person first.
  bool ask_through_unknown{true};
  // A go-to that failed "blocked ... at (x, y)" (the Navigational Agent saw an
  // obstacle the map does not have) marks that spot lethal for the replans of
  // the task: a disc of this radius about it (a person, a cart).
  double blocked_mark_radius_m{0.45};
  double propose_within{0.15};  // second route within 15 % of the best: ask the person
  bool interactive{true};
  std::uint8_t max_replans{2};
  std::uint8_t max_query_rounds{3};
  double failed_route_penalty_m{50.0};  // added to each edge of a route that failed
};

enum class PlannerStage : std::uint8_t { kIdle, kLocate, kDoors, kConfirm, kExecuting };
[[nodiscard]] std::string_view to_string(PlannerStage s) noexcept;

struct PlannerCounters {
  std::uint32_t tasks{0};
  std::uint32_t plans_made{0};
  std::uint32_t proposals{0};
  std::uint32_t proposals_declined{0};
  std::uint32_t replans{0};
  std::uint32_t failures{0};
  std::uint32_t door_queries{0};
  std::uint32_t grid_failures{0};
  std::uint32_t unknown_asks{0};  // the only route crossed unknown space: the person was asked
  std::uint32_t unknown_declined{0};
  std::uint32_t blocked_marks{0};  // spots marked from "blocked at" failures
  std::uint32_t cancelled{0};
};

// Whoever hands a plan's grid legs on to the acting agents. The Planner calls
// it with each new plan before it asks the Plan Sequencer to execute that plan,
// so the legs are published before any step of the plan can start (a lane's
// messages and the sink's publication are both release-ordered on the
// planner's thread). False: the legs could not be handed on; the Planner then
// fails the task instead of sending a plan whose legs would be missing.
class PlanSink {
 public:
  virtual ~PlanSink() = default;
  [[nodiscard]] virtual bool on_plan(const Plan& plan) noexcept = 0;
};

class PlannerAgent final : public cas::CasAgent {
 public:
  // `workspace` must hold the grid's cells (GridWorkspace<N>::view()).
  PlannerAgent(cas::MessagePort& port, acl::AgentId me, const world::WorldModel& world,
               WorkspaceView workspace, acl::AgentId world_modeller, acl::AgentId sequencer,
               acl::AgentId person_agent, const PlannerConfig& cfg = {}) noexcept;

  // Set-up (before the thread starts): inflates the grid. kNoGrid is allowed:
  // the plan then has no waypoints and navigation refines the legs itself.
  [[nodiscard]] GridStatus configure_grid() noexcept;
  // Set-up: where new plans are handed over (nullptr: nobody; see PlanSink).
  void set_plan_sink(PlanSink* sink) noexcept { sink_ = sink; }

  void step(std::int64_t now_ms) noexcept;
  void step_task(rt::TaskContext& tc) noexcept {
    step(tc.now_ns() / 1'000'000 + utc_offset_ms_);
    tc.alive();
  }
  void set_utc_offset_ms(std::int64_t ms) noexcept {
    utc_offset_ms_ = ms;
    CasAgent::set_utc_offset_ms(ms);
  }

  [[nodiscard]] PlannerStage stage() const noexcept { return stage_; }
  [[nodiscard]] const Plan& plan() const noexcept { return plan_; }
  [[nodiscard]] cas::TermRef task() const noexcept { return task_; }
  [[nodiscard]] cas::TermRef execution() const noexcept { return exec_; }
  [[nodiscard]] std::string_view last_failure() const noexcept { return last_failure_.view(); }
  [[nodiscard]] const PlannerCounters& planner_counters() const noexcept { return counters_; }
  [[nodiscard]] world::DoorState believed_door(std::uint8_t d) const noexcept {
    return d < world::kMaxDoors ? door_state_[d] : world::DoorState::kUnknown;
  }
  [[nodiscard]] GridPlanner& grid() noexcept { return grid_; }

 protected:
  [[nodiscard]] cas::RequestDecision decide(acl::AgentId from, acl::TermView a) noexcept override;
  void intention_adopted(cas::TermRef a) noexcept override;
  void intention_dropped(cas::TermRef a) noexcept override;
  void desire_failed(cas::TermRef a, acl::AgentId by, std::string_view why) noexcept override;
  void on_desire_achieved(cas::TermRef a, acl::AgentId by) noexcept override;
  void query_failed(cas::TermRef beta) noexcept override;

 private:
  enum class Ask : std::uint8_t { kNo, kPending, kAnswered };
  void advance() noexcept;
  void locate() noexcept;
  void doors() noexcept;
  void choose() noexcept;
  void build(const Route& first, const Route* fallback) noexcept;
  void execute(const Plan& p) noexcept;
  [[nodiscard]] bool ask_unknown(const Route& r) noexcept;
  void grid_failure(GridStatus g, double from_x, double from_y, double to_x, double to_y) noexcept;
  // Where the leg to the route's place j ends: its pose, or for a corridor
  // passed on the way the point on its axis abreast of the next door.
  void transit_point(const Route& r, std::size_t j, double& x_m, double& y_m) const noexcept;
  [[nodiscard]] bool make_plan(const Route& r, Plan& out, bool compact) noexcept;
  [[nodiscard]] bool write_plan(const Plan& p, cas::TermSlot& out) const noexcept;
  void fail(std::string_view why) noexcept;
  void cleanup() noexcept;
  void forget_robot_position() noexcept;
  [[nodiscard]] std::uint8_t nearest_place(double x_m, double y_m) const noexcept;
  [[nodiscard]] std::string_view place_name(std::uint8_t i) const noexcept;

  const world::WorldModel& world_;
  PlannerConfig cfg_;
  PlanSink* sink_{nullptr};
  RouteGraph graph_{};
  GridPlanner grid_;
  std::array<world::DoorState, world::kMaxDoors> door_state_{};
  std::array<Ask, world::kMaxDoors> asked_{};
  std::array<cas::TermRef, world::kMaxDoors> door_query_{};
  std::array<double, kMaxEdges> extra_cost_{};
  PlannerStage stage_{PlannerStage::kIdle};
  cas::TermRef task_{cas::kNoTerm};
  cas::TermRef exec_{cas::kNoTerm};
  cas::TermRef confirm_{cas::kNoTerm};
  cas::TermRef locate_query_{cas::kNoTerm};
  bool locate_failed_{false};
  bool confirm_answered_{false};
  bool confirm_yes_{false};
  bool confirm_unknown_{false};  // the pending confirmation is of a route through unknown space
  Plan pending_{};               // that route's plan, executed on "yes"
  std::uint8_t goal_{world::kNoIndex};
  std::uint8_t start_{world::kNoIndex};
  std::uint8_t query_rounds_{0};
  std::uint8_t replans_{0};
  Route best_{};
  Route second_{};
  Plan plan_{};
  Plan scratch_{};
  cas::TermSlot term_{};
  cas::TermSlot robot_{};
  double start_x_m_{0.0};  // the chair's pose when located metrically
  double start_y_m_{0.0};
  bool start_pose_known_{false};
  acl::BoundedText<96> last_failure_{};
  acl::BoundedText<96> fail_text_{};  // the reason handed to the CAS (kept as a view)
  std::int64_t utc_offset_ms_{0};
  PlannerCounters counters_{};
};

}  // namespace marca::agents::planner
