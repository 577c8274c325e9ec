// The deterministic world-variant generator (variant.hpp). The draw order
// below is part of the experiment's definition: changing it changes every
// variant (docs/experiment.md, "Variant generator v2").
#include "marca/experiment/variant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace marca::experiment {

namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t s) : x_(s) {}
  std::uint64_t next() {
    std::uint64_t z = (x_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t x_;
};

double distance(const sim::Pose2& a, const sim::Pose2& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

const char* level_text(std::uint8_t l) { return l == 0 ? "low" : l == 1 ? "medium" : "high"; }

// Candidates for start and goal: every place but doors, and but those only
// reachable through a door that is closed when the world starts (the
// runner's route stand-in cannot open it).
std::vector<std::size_t> candidate_places(const sim::Places& p) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < p.places.size(); ++i) {
    const sim::Place& pl = p.places[i];
    if (pl.kind == "door") continue;
    bool closed_door = false;
    bool open_way = false;
    for (const sim::Door& d : p.doors) {
      if (d.between[0] != pl.name && d.between[1] != pl.name) continue;
      if (d.state == sim::DoorState::kClosed) closed_door = true;
      else open_way = true;
    }
    for (const sim::Link& l : p.links) {
      if (l.between[0] == pl.name || l.between[1] == pl.name) open_way = true;
    }
    // Places inside another place (a dock in the lab) have no door of their own.
    if (closed_door && !open_way) continue;
    out.push_back(i);
  }
  return out;
}

}  // namespace

std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t episode, std::uint64_t stream) noexcept {
  Rng r(seed * 0xd1342543de82ef95ULL ^ (episode + 1U) * 0x9e3779b97f4a7c15ULL ^ stream * 0xbf58476d1ce4e5b9ULL);
  (void)r.next();
  return r.next();
}

std::string WorldVariant::describe() const {
  char b[96];
  std::string s = world_name + ": " + start_name + " -> " + goal;
  std::snprintf(b, sizeof b, ", battery %.0f%% (%s)", battery_soc_pct, level_text(battery_level));
  s += b;
  std::snprintf(b, sizeof b, ", occupant %s (%.2f)",
                fatigue_level == 0 ? "tired" : fatigue_level == 1 ? "somewhat tired" : "rested", occupant_fatigue);
  s += b;
  s += ", " + std::to_string(people.size()) + (people.size() == 1 ? " person" : " people");
  if (!critical_door.empty()) {
    std::snprintf(b, sizeof b, " closed until %.0f s", door_open_s);
    s += ", " + critical_door + b;
  }
  return s;
}

void WorldVariant::apply(sim::ScenarioWorld& w) const {
  sim::Scenario& sc = w.scenario;
  sc.start = start;
  sc.start_place = start_name == "scenario start" ? std::string() : start_name;
  sc.goal = goal;
  sc.commands.clear();
  sim::UserCommand c;
  c.at_s = 1.0;
  c.text = "go to " + goal;
  c.kind = sim::CommandKind::kGoTo;
  c.target = goal;
  sc.commands.push_back(c);
  sc.people = people;
  sc.door_events = door_events;
  sc.faults.clear();  // the experiment measures the selection, not the fault reactions
  sc.battery_soc_pct = battery_soc_pct;
  sc.occupant_fatigue = occupant_fatigue;
  sc.seed = mission_seed;
  sc.duration_s = duration_s;
}

bool VariantGenerator::load(const std::vector<std::string>& scenario_paths, std::string& error) {
  paths_.clear();
  worlds_.clear();
  if (scenario_paths.empty()) {
    error = "no scenario files to vary";
    return false;
  }
  for (const std::string& path : scenario_paths) {
    auto r = sim::load_scenario_world(path);
    if (!r) {
      error = r.error().message();
      return false;
    }
    World w;
    w.loaded = std::move(*r);
    w.places = candidate_places(w.loaded.places);
    if (w.places.size() < 2) {
      error = path + ": its places file has fewer than two places to start from and go to";
      return false;
    }
    for (const sim::Door& d : w.loaded.places.doors) {
      if (!d.critical) continue;
      for (const std::string& side : d.between) {
        for (std::size_t i : w.places) {
          const sim::Place& pl = w.loaded.places.places[i];
          if (pl.name == side && pl.kind != "corridor") w.critical_goals.push_back(i);
        }
      }
    }
    paths_.push_back(path);
    worlds_.push_back(std::move(w));
  }
  // People pool: every scenario's scripted people, offered to the worlds on the same map.
  for (World& w : worlds_) {
    for (const World& o : worlds_) {
      if (o.loaded.scenario.map_path != w.loaded.scenario.map_path) continue;
      for (const sim::PersonScript& p : o.loaded.scenario.people) {
        const bool dup = std::any_of(w.people.begin(), w.people.end(),
                                     [&](const sim::PersonScript& q) { return q.name == p.name; });
        if (!dup) w.people.push_back(p);
      }
    }
  }
  return true;
}

WorldVariant VariantGenerator::generate(std::uint64_t seed, std::size_t episode, double max_duration_s) const {
  WorldVariant v;
  if (worlds_.empty()) return v;
  Rng rng(mix_seed(seed, episode, 1));
  v.world = rng.below(worlds_.size());
  const World& w = worlds_[v.world];
  const sim::Scenario& sc = w.loaded.scenario;
  const sim::Places& pl = w.loaded.places;
  v.world_name = sc.name;

  // Start: the scenario's own pose (the trap of local_minimum.yaml, ...) or a place.
  const double u_start = rng.uniform();
  const std::size_t start_pick = rng.below(w.places.size());
  if (u_start < 0.35) {
    v.start = sc.start;
    v.start_name = sc.start_place.empty() ? "scenario start" : sc.start_place;
  } else {
    // A dock is no start: the chair stands in it facing the wall and would
    // have to back out, which no unit does (docs/experiment.md).
    const sim::Place* p = &pl.places[w.places[start_pick]];
    for (std::size_t k = 1; k < w.places.size() && p->kind == "dock"; ++k) {
      p = &pl.places[w.places[(start_pick + k) % w.places.size()]];
    }
    v.start = p->pose;
    v.start_name = p->name;
  }

  // Goal: behind a critical door, the scenario's own, or any other place; at
  // least 3 m from the start.
  const auto acceptable = [&](const sim::Place& g) {
    return g.name != v.start_name && distance(g.pose, v.start) >= 3.0;
  };
  const double u_goal = rng.uniform();
  const sim::Place* goal = nullptr;
  if (u_goal < 0.30 && !w.critical_goals.empty()) {
    goal = &pl.places[w.critical_goals[rng.below(w.critical_goals.size())]];
  } else if (u_goal < 0.55 && !sc.goal.empty()) {
    goal = pl.find_place(sc.goal);
  }
  for (int tries = 0; tries < 16 && (goal == nullptr || !acceptable(*goal)); ++tries) {
    goal = &pl.places[w.places[rng.below(w.places.size())]];
  }
  if (goal == nullptr || !acceptable(*goal)) {
    // Bounded fallback: the farthest candidate (there are at least two).
    double best = -1.0;
    for (std::size_t i : w.places) {
      const double d = pl.places[i].name == v.start_name ? -1.0 : distance(pl.places[i].pose, v.start);
      if (d > best) {
        best = d;
        goal = &pl.places[i];
      }
    }
  }
  v.goal = goal->name;

  // Critical door next to the goal: closed at the start in 80% of such
  // episodes, opened by a person 15..50 s in.
  const double u_door = rng.uniform();
  const double open_s = rng.uniform(15.0, 50.0);
  for (const sim::Door& d : pl.doors) {
    if (!d.critical || (d.between[0] != v.goal && d.between[1] != v.goal)) continue;
    if (u_door < 0.8) {
      v.critical_door = d.name;
      v.door_open_s = std::round(open_s);
      v.door_events.push_back(sim::DoorEvent{0.0, d.name, sim::DoorState::kClosed, 0});
      v.door_events.push_back(sim::DoorEvent{v.door_open_s, d.name, sim::DoorState::kOpen, 0});
    }
    break;
  }

  // Battery: the Navigational RE thresholds are 20% and 50%; low stays above
  // the BMS critical alarm (10%), which would stop the chair outright.
  v.battery_level = static_cast<std::uint8_t>(rng.below(3));
  static constexpr double kLo[3] = {12.0, 25.0, 55.0};
  static constexpr double kHi[3] = {19.0, 45.0, 95.0};
  v.battery_soc_pct = std::round(rng.uniform(kLo[v.battery_level], kHi[v.battery_level]));

  // People: 0..2 of the pool, each shifted -5..+10 s and 0.8..1.2 x speed;
  // one standing within 1.5 m of the start is left out.
  const std::size_t max_people = std::min<std::size_t>(w.people.size(), 2);
  const std::size_t n_people = rng.below(max_people + 1);
  std::vector<std::size_t> pool(w.people.size());
  for (std::size_t i = 0; i < pool.size(); ++i) pool[i] = i;
  for (std::size_t k = 0; k < n_people; ++k) {
    const std::size_t j = k + rng.below(pool.size() - k);
    std::swap(pool[k], pool[j]);
    sim::PersonScript p = w.people[pool[k]];
    p.start_s = std::max(0.0, p.start_s + rng.uniform(-5.0, 10.0));
    p.speed_mps *= rng.uniform(0.8, 1.2);
    const double d0 = std::hypot(p.path.front().x_m - v.start.x_m, p.path.front().y_m - v.start.y_m);
    if (d0 >= 1.5) v.people.push_back(std::move(p));
  }
  std::sort(v.people.begin(), v.people.end(),
            [](const sim::PersonScript& a, const sim::PersonScript& b) { return a.name < b.name; });

  // The occupant (v2, drawn last so that every earlier draw is v1's): rested,
  // somewhat tired or tired, a third each. Tired stays below the fatigue at
  // which the simulated person answers "unable" (0.9).
  v.fatigue_level = static_cast<std::uint8_t>(rng.below(3));
  static constexpr double kFatigueLo[3] = {0.65, 0.35, 0.0};
  static constexpr double kFatigueHi[3] = {0.88, 0.60, 0.20};
  v.occupant_fatigue = std::round(100.0 * rng.uniform(kFatigueLo[v.fatigue_level], kFatigueHi[v.fatigue_level])) / 100.0;

  v.mission_seed = mix_seed(seed, episode, 2);
  v.duration_s = max_duration_s;  // the start and goal are new: the scenario's own limit does not fit them
  return v;
}

}  // namespace marca::experiment
