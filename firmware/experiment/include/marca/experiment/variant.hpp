// The world variants of the experiment: every episode is a mission in a world
// drawn deterministically from (seed, episode) alone, never from the policy,
// so every policy meets the same sequence. A variant picks a base scenario,
// the start (a place or the scenario's own pose, e.g. the local-minimum trap),
// the goal (sometimes behind a closed critical door that a person opens
// later), people crossing (from the scenarios' own scripts, shifted in time
// and speed) and the battery's state of charge (low / medium / high robot
// energy) and how tired the occupant is (human energy). docs/experiment.md
// lists the probabilities.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "marca/sim/scenario.hpp"

namespace marca::experiment {

// A 64-bit mix of (seed, episode, stream): the variant's random numbers.
[[nodiscard]] std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t episode, std::uint64_t stream) noexcept;

struct WorldVariant {
  std::size_t world{0};          // index into the generator's worlds
  std::string world_name;
  sim::Pose2 start{};
  std::string start_name;        // the place, or "scenario start"
  std::string goal;
  std::uint8_t battery_level{2}; // 0 low (RE low), 1 medium, 2 high
  double battery_soc_pct{85.0};
  std::uint8_t fatigue_level{2};  // the occupant: 0 tired, 1 somewhat tired, 2 rested (as HE reads)
  double occupant_fatigue{0.0};   // sim::Scenario::occupant_fatigue
  std::vector<sim::PersonScript> people;
  std::vector<sim::DoorEvent> door_events;
  std::string critical_door;     // closed at the start; empty = none
  double door_open_s{0.0};       // when a person opens it
  std::uint64_t mission_seed{1}; // sensor noise, the person's behaviour
  double duration_s{150.0};

  // One line: "default: lab -> Ana's office, battery 34% (medium), occupant tired (0.74), 1 person, door-meeting closed until 31 s".
  [[nodiscard]] std::string describe() const;
  // Writes the variant into a loaded world (what MissionOptions::tweak calls).
  void apply(sim::ScenarioWorld& w) const;
};

class VariantGenerator {
 public:
  // Loads each scenario world once; false with the file's error.
  [[nodiscard]] bool load(const std::vector<std::string>& scenario_paths, std::string& error);
  [[nodiscard]] WorldVariant generate(std::uint64_t seed, std::size_t episode, double max_duration_s) const;
  [[nodiscard]] const std::vector<std::string>& paths() const noexcept { return paths_; }
  [[nodiscard]] std::size_t size() const noexcept { return worlds_.size(); }

 private:
  struct World {
    sim::ScenarioWorld loaded;
    std::vector<std::size_t> places;         // start and goal candidates (indices into places)
    std::vector<std::size_t> critical_goals; // places behind a critical door
    std::vector<sim::PersonScript> people;   // the pool: every scenario's people on this map
  };
  std::vector<std::string> paths_;
  std::vector<World> worlds_;
};

}  // namespace marca::experiment
