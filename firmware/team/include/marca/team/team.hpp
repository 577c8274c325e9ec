// Team: the MARCA agents composed for the controller's agents slot. One object,
// allocated once before start (it is large: the planner's grid workspace and
// the localiser's likelihood field live inside), holds the ACL bus and every
// agent, statically sized. It plugs into controller::Controller as its
// MotionPlanner:
//
//   agents task (lane 0, every cycle)   human channel in -> World Modeller ->
//                                       Agenda -> Plan Sequencer -> Manipulation
//                                       -> Navigational: the wanted (v, omega)
//   drive task (filter)                 Sentry: reflexes and voluntary caps on
//                                       whatever won (joystick or plan); the
//                                       Plan Sequencer's block holds it at zero
//   drive task (emit)                   prompts for the person, renumbered on
//                                       one wire sequence
//   planner lane (lane 1, off the loop) step_planner(): the Planner Agent, on a
//                                       thread of its own (marca-fw, marca sim
//                                       --realtime) or between cycles (lockstep)
//
// docs/architecture.md draws it; docs/agents-wiring.md lists every link.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "marca/acl/bus.hpp"
#include "marca/agents/agenda/agenda_agent.hpp"
#include "marca/agents/cas/iai.hpp"
#include "marca/agents/manipulation/manipulation.hpp"
#include "marca/agents/navigational/nav_agent.hpp"
#include "marca/agents/plan_sequencer/plan_sequencer.hpp"
#include "marca/agents/planner/planner_agent.hpp"
#include "marca/agents/sentry/sentry_agent.hpp"
#include "marca/agents/world/world.hpp"
#include "marca/agents/world_modeller/world_modeller_agent.hpp"
#include "marca/controller/kinematics.hpp"
#include "marca/rt/ring.hpp"

namespace marca::team {

// Largest map the team takes unless the configuration says otherwise
// (world.max_cells): 2^22 cells, e.g. 2048 x 2048 at 5 cm = 102 m x 102 m.
// The team allocates what the map it is given needs, once, before start
// (map_memory(); docs/planner.md has the table).
inline constexpr std::size_t kDefaultMaxMapCells = std::size_t{1} << 22;
// Planner and localiser memory for a map of width x height cells planned at cell_m.
struct MapMemory {
  std::size_t map_cells{0};
  std::size_t plan_cells{0};
  std::size_t bytes{0};  // the planner's workspace plus the localiser's field
};
[[nodiscard]] MapMemory map_memory(std::uint32_t width, std::uint32_t height, double resolution_m,
                                   double cell_m) noexcept;
inline constexpr std::size_t kAgents = 8;
inline constexpr acl::Lane kLoopLane = 0;
inline constexpr acl::Lane kPlannerLane = 1;
using TeamBus = acl::AclBus<kAgents, 2, 16, 256>;

struct TeamConfig {
  agents::navigational::NavConfig nav{};
  agents::navigational::FactorConfig factors{};
  agents::sentry::SentryConfig sentry{};
  agents::sentry::PersonPreferences person{};
  agents::world_modeller::WorldModellerConfig world_modeller{};
  agents::planner::PlannerConfig planner{};
  agents::agenda::AgendaConfig agenda{};
  agents::manipulation::ManipulationConfig manipulation{};
  // UTC milliseconds at loop time 0 (stamps :X-timestamp). The simulator
  // passes a fixed epoch so runs are byte-identical; marca-fw the real clock.
  std::int64_t utc_offset_ms{0};
  double door_approach_m{1.3};  // see align_doors(): the footrests reach 0.8 m ahead of the axle
  std::size_t max_map_cells{kDefaultMaxMapCells};  // a larger map is refused by configure()
};

// The person is an agent on the bus too ("person"): the human channel's
// resume reaches the Plan Sequencer as its request (resume).
// Who asked the person: a reply goes back to the agent whose prompt it answers.
enum class PromptOwner : std::uint8_t { kNone, kNavigational, kManipulation, kAgenda };

struct TeamCounters {
  std::uint64_t cycles{0};
  std::uint32_t user_commands{0};
  std::uint32_t user_commands_refused{
      0};  // the Agenda said unknown place / queue full / nothing to do
  std::uint32_t replies{0};
  std::uint32_t replies_unmatched{0};  // no prompt of ours had that wire seq (stale or foreign)
  std::uint32_t prompts{0};
  std::uint32_t prompts_dropped{0};    // more prompts in one cycle than a command carries
  std::uint32_t bad_prompt_frames{0};  // a unit produced a frame the codec refused
  std::uint32_t legs_received{0};      // grid legs handed over by the planner lane
  std::uint32_t plans_refused{
      0};  // plan ring full: the Planner failed that task (never a plan without legs)
  std::uint32_t steps_without_leg{
      0};  // a go-to step started with no grid leg (a world without a grid)
  std::uint32_t paths_set{0};
  std::uint32_t sentry_reflex_cycles{0};
  std::uint32_t blocked_cycles{0};  // the Plan Sequencer held the chair
  std::uint32_t resumes_sent{0};  // the person's resume, as request (resume) to the Plan Sequencer
  std::uint32_t resumes_agreed{0};
  std::uint32_t resumes_refused{0};
  std::uint32_t resume_send_failed{0};
  std::uint32_t person_inbox_other{0};  // anything else addressed to the person (counted, dropped)
};

// A planner leg handed from lane 1 to lane 0: the go-to's destination label and
// its grid waypoints, with two more around each doorway it crosses.
inline constexpr std::size_t kLegPoints = 2 * agents::planner::kMaxWaypoints + 8;
struct Leg {
  agents::world::Name place;
  agents::navigational::Point2
      place_pose{};  // the go-to's pose; the leg may end short of it (transit)
  std::array<agents::navigational::Point2, kLegPoints> points{};
  std::uint8_t count{0};
};

// Door alignment: a chair 1.1 m long turning inside a 1 m doorway sweeps its
// footrests into the frame, so every leg segment that crosses a door is
// replaced by one that meets the doorway square on: `approach_m` before the
// door's centre along its normal, the centre, `approach_m` after. Points past
// the leg's capacity are dropped (the tracker then cuts that corner).
// With a costmap, each approach point is where the chair can be and turn
// into the doorway: clear of the lethal band and with room for the footprint
// to turn from the heading it arrives on (a chair leg or a bin SLAM mapped
// beside a door moves the point, 5 cm at a time, between 0.6 m and approach_m).
void align_doors(Leg& leg, const agents::world::DoorTable& doors,
                 const agents::world::GridView& grid, double approach_m,
                 const agents::planner::GridPlanner* costmap = nullptr) noexcept;

// Every grid leg of one plan, handed from the planner lane to the loop lane as
// one object (PlanSink): a step of the plan never starts before its leg is there.
struct PlanLegs {
  std::array<Leg, agents::planner::kMaxPlanSteps> legs{};
  std::size_t count{0};
};

// The chair's last localised pose, published by the loop for other threads
// (a seqlock: the loop is the only writer; a reader retries a torn read).
class PublishedPose {
 public:
  // The field stores are release and the loads acquire (rather than fences,
  // which ThreadSanitizer cannot model): the odd seq is seen before any new
  // field, and a reader's fields are read before its second look at seq.
  void publish(double x_m, double y_m, double theta_rad) noexcept {
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1U, std::memory_order_relaxed);  // odd: being written
    x_.store(x_m, std::memory_order_release);
    y_.store(y_m, std::memory_order_release);
    th_.store(theta_rad, std::memory_order_release);
    seq_.store(s + 2U, std::memory_order_release);
  }
  // False when nothing was published yet or the writer kept overlapping (bounded).
  [[nodiscard]] bool read(double& x_m, double& y_m, double& theta_rad,
                          std::uint32_t& seq) const noexcept {
    for (int attempt = 0; attempt < 8; ++attempt) {
      const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
      if (s0 == 0U) return false;
      if ((s0 & 1U) != 0U) continue;
      x_m = x_.load(std::memory_order_acquire);
      y_m = y_.load(std::memory_order_acquire);
      theta_rad = th_.load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        seq = s0;
        return true;
      }
    }
    return false;
  }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<double> x_{0.0};
  std::atomic<double> y_{0.0};
  std::atomic<double> th_{0.0};
};

// What other threads may read while the loop runs (published each cycle).
struct TeamStatus {
  std::atomic<std::uint32_t> done{0};  // the Agenda's goals achieved
  std::atomic<std::uint32_t> failed{0};
  std::atomic<std::uint32_t> cancelled{0};
  std::atomic<bool> driving{false};  // a navigation skill unit runs
  std::atomic<bool> blocked{false};  // the Plan Sequencer holds the chair
  PublishedPose pose;                // the World Modeller's estimate, while localised
};

class Team final : public controller::MotionPlanner, private agents::planner::PlanSink {
 public:
  // `world` is filled (places, doors, grid view over caller-owned cells) and
  // outlives the team. Construct off the real-time path (use make()).
  Team(agents::world::WorldModel& world, const TeamConfig& cfg) noexcept;
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() override = default;

  // The team is too large for a stack: one heap allocation at set-up.
  [[nodiscard]] static std::unique_ptr<Team> make(agents::world::WorldModel& world,
                                                  const TeamConfig& cfg);

  // Set-up: grid inflation, localiser field, capabilities, labels. Null when
  // ready, else what is wrong (static text). `start` is the chair's pose in the
  // map frame (the dock, the last known pose).
  [[nodiscard]] const char* configure(const agents::world_modeller::Pose2& start) noexcept;

  // ---- controller::MotionPlanner (the loop lane)
  [[nodiscard]] bool plan(const controller::Pose2d& pose, const hal::SensorSnapshot& s,
                          std::int64_t now_ns, controller::Twist& out) noexcept override;
  [[nodiscard]] controller::FilterVerdict filter(const controller::Twist& wanted,
                                                 const hal::SensorSnapshot& s, std::int64_t now_ns,
                                                 bool stopped) noexcept override;
  void emit(hal::ActuatorCommand& cmd) noexcept override;
  // The Sentry judges the laser (stale, stuck) with TeamConfig::sentry's
  // limits; the SafetyMonitor leaves those checks to it.
  [[nodiscard]] bool owns_laser_checks() const noexcept override { return true; }

  // ---- the planner lane: one thread only (never the loop's)
  void step_planner(std::int64_t now_ns) noexcept;

  // ---- a person at the keyboard / a voice front end (loop lane)
  agents::agenda::CommandResult user_go_to(std::string_view label) noexcept {
    return agenda_.user_go_to(label);
  }

  // ---- inspection (same lane as the agent inspected)
  [[nodiscard]] TeamBus& bus() noexcept { return *bus_; }
  [[nodiscard]] const TeamBus& bus() const noexcept { return *bus_; }
  [[nodiscard]] agents::agenda::AgendaAgent& agenda() noexcept { return agenda_; }
  [[nodiscard]] agents::world_modeller::WorldModellerAgent& world_modeller() noexcept {
    return wm_;
  }
  [[nodiscard]] agents::planner::PlannerAgent& planner() noexcept { return planner_; }
  [[nodiscard]] agents::plan_sequencer::PlanSequencer& sequencer() noexcept { return seq_; }
  [[nodiscard]] agents::navigational::NavigationalAgent& navigational() noexcept { return nav_; }
  [[nodiscard]] agents::manipulation::ManipulationAgent& manipulation() noexcept { return manip_; }
  [[nodiscard]] agents::sentry::SentryAgent& sentry() noexcept { return sentry_; }
  [[nodiscard]] const agents::sentry::SentryVerdict& last_verdict() const noexcept {
    return verdict_;
  }
  [[nodiscard]] const TeamCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const TeamStatus& status() const noexcept { return status_; }
  // Every agent, for hosts that walk them (logging SKB changes, the tests'
  // "nothing of the task remains").
  [[nodiscard]] std::array<agents::cas::CasAgent*, 7> all() noexcept {
    return {&agenda_, &planner_, &wm_, &seq_, &nav_, &manip_, &sentry_};
  }
  // The skill unit driving now ("reactive", "deliberative", "human") or "idle".
  [[nodiscard]] std::string_view active_skill() const noexcept;
  // The current plan's leg to `place` as the Navigational Agent drives it
  // (doors met square on); null when the plan has none. Loop thread only.
  [[nodiscard]] const Leg* leg_for(std::string_view place) const noexcept {
    for (std::size_t k = 0; k < leg_count_; ++k) {
      if (legs_[k].place.view() == place) return &legs_[k];
    }
    return nullptr;
  }
  [[nodiscard]] std::int64_t utc_ms(std::int64_t now_ns) const noexcept {
    return now_ns / 1'000'000 + cfg_.utc_offset_ms;
  }

 private:
  struct Ids {
    acl::AgentId agenda{}, planner{}, wm{}, seq{}, nav{}, manip{}, sentry{}, person{};
  };
  struct WirePrompt {
    PromptOwner owner{PromptOwner::kNone};
    std::uint16_t wire_seq{0};
    std::uint16_t local_seq{0};
  };
  static Ids register_agents(TeamBus& bus) noexcept;
  void human_in(const hal::SensorSnapshot& s) noexcept;
  void collect_prompts() noexcept;
  void queue_prompt(PromptOwner owner, const hal::hmi::Prompt& p) noexcept;
  void route_reply(const hal::hmi::Reply& r) noexcept;
  void send_resume() noexcept;
  void drain_person_inbox() noexcept;
  void take_legs() noexcept;
  void feed_path() noexcept;
  // agents::planner::PlanSink, on the planner lane.
  [[nodiscard]] bool on_plan(const agents::planner::Plan& plan) noexcept override;

  agents::world::WorldModel& world_;
  TeamConfig cfg_;
  std::unique_ptr<TeamBus> bus_;  // before the ports and agents that refer to it
  agents::cas::BusPort<TeamBus> port_;
  Ids ids_;
  // Caller-invisible work memory of the planner and the localiser, sized for
  // the map at construction (nothing when it exceeds max_map_cells).
  std::unique_ptr<agents::planner::PlannerBuffers> workspace_;
  std::unique_ptr<float[]> field_;
  std::size_t field_cells_{0};
  agents::manipulation::QueuedHumanChannel<8> manip_channel_{};
  agents::agenda::AgendaAgent agenda_;
  agents::world_modeller::WorldModellerAgent wm_;
  agents::planner::PlannerAgent planner_;
  agents::plan_sequencer::PlanSequencer seq_;
  agents::navigational::NavigationalAgent nav_;
  agents::manipulation::ManipulationAgent manip_;
  agents::sentry::SentryAgent sentry_;

  // Planner lane -> loop lane: the grid legs of each new plan, whole.
  rt::Ring<PlanLegs, 4> plans_ring_{};
  PlanLegs outgoing_{};  // planner lane: built here, then pushed
  PlanLegs incoming_{};  // loop lane: popped here
  std::array<Leg, agents::planner::kMaxPlanSteps> legs_{};
  std::size_t leg_count_{0};
  agents::cas::TermRef fed_step_{agents::cas::kNoTerm};

  // The human channel.
  std::array<WirePrompt, 16> wire_{};
  std::size_t wire_next_{0};
  std::uint16_t wire_seq_{0};
  hal::HumanOutbox outbox_{};
  acl::AclMessage scratch_{};  // the person's messages (no 1.8 KiB stack copies)

  agents::sentry::SentryVerdict verdict_{};
  std::int64_t first_filter_ns_{-1};  // the loop's first filter() (the laser's start-up grace)
  bool seen_scan_{false};             // the laser has delivered a scan since start
  std::int64_t now_ms_{0};
  TeamCounters counters_{};
  TeamStatus status_{};
};

}  // namespace marca::team
