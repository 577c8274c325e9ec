// Places-graph search: dense Dijkstra over at most kMaxPlaces nodes.
#include "marca/agents/planner/route_graph.hpp"

#include <cmath>
#include <limits>

namespace marca::agents::planner {
namespace {
using world::kNoIndex;
using world::PlaceKind;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool traversable(const world::Place* p) noexcept {
  return p != nullptr && p->kind != PlaceKind::kBuilding && p->kind != PlaceKind::kFloor;
}
double distance(const world::Place& a, const world::Place& b) noexcept {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}
}  // namespace

std::string_view to_string(RouteStatus s) noexcept {
  switch (s) {
    case RouteStatus::kOk: return "ok";
    case RouteStatus::kBadPlace: return "unknown or non-traversable place";
    case RouteStatus::kNoRoute: return "no route over the places graph";
    case RouteStatus::kTooLong: return "route longer than the plan can hold";
  }
  return "unknown";
}

Passage passage_of(const world::Door& d, world::DoorState s) noexcept {
  switch (s) {
    case world::DoorState::kOpen: return Passage::kFree;
    // A critical door nobody has seen may be shut, and the chair cannot open
    // it: plan the person's (open-door D) ahead (done at once if it is open).
    case world::DoorState::kUnknown: return d.critical ? Passage::kPerson : Passage::kFree;
    case world::DoorState::kClosed:
      if (d.has_opener) return Passage::kOpener;
      if (d.critical) return Passage::kPerson;
      return Passage::kImpassable;
    case world::DoorState::kLocked: return Passage::kImpassable;
  }
  return Passage::kImpassable;
}

bool Route::same_as(const Route& o) const noexcept {
  if (count != o.count) return false;
  for (std::size_t k = 0; k < count; ++k) {
    if (places[k] != o.places[k] || (k > 0 && doors[k] != o.doors[k])) return false;
  }
  return true;
}

void RouteGraph::build(const world::PlaceTable& places, const world::DoorTable& doors) noexcept {
  places_ = &places;
  doors_ = &doors;
  edge_count_ = 0;
  for (std::size_t d = 0; d < doors.size() && edge_count_ < kMaxEdges; ++d) {
    const world::Door* door = doors.get(static_cast<std::uint8_t>(d));
    const world::Place* a = places.get(door->place_a);
    const world::Place* b = places.get(door->place_b);
    if (!traversable(a) || !traversable(b)) continue;
    edges_[edge_count_++] = {door->place_a, door->place_b, static_cast<std::uint8_t>(d), distance(*a, *b)};
  }
  for (std::size_t i = 0; i < places.size() && edge_count_ < kMaxEdges; ++i) {
    const world::Place* p = places.get(static_cast<std::uint8_t>(i));
    const world::Place* parent = places.get(p->parent);
    if (!traversable(p) || !traversable(parent)) continue;
    edges_[edge_count_++] = {static_cast<std::uint8_t>(i), p->parent, kNoIndex, distance(*p, *parent)};
  }
}

std::size_t RouteGraph::edge_between(std::uint8_t a, std::uint8_t b, std::uint8_t door) const noexcept {
  for (std::size_t e = 0; e < edge_count_; ++e) {
    const Edge& x = edges_[e];
    if (x.door == door && ((x.a == a && x.b == b) || (x.a == b && x.b == a))) return e;
  }
  return kMaxEdges;
}

RouteStatus RouteGraph::dijkstra(std::uint8_t from, std::uint8_t to,
                                 const std::array<double, kMaxEdges>& edge_cost,
                                 std::size_t banned_edge, Route& out) const noexcept {
  out = Route{};
  const std::size_t n = places_->size();
  std::array<double, world::kMaxPlaces> dist{};
  std::array<std::uint8_t, world::kMaxPlaces> via{};  // edge index reaching the node
  std::array<bool, world::kMaxPlaces> done{};
  dist.fill(kInf);
  via.fill(0xFF);
  dist[from] = 0.0;
  for (std::size_t round = 0; round < n; ++round) {
    std::size_t u = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!done[i] && dist[i] < kInf && (u == n || dist[i] < dist[u])) u = i;
    }
    if (u == n) break;
    done[u] = true;
    if (u == to) break;
    for (std::size_t e = 0; e < edge_count_; ++e) {
      if (e == banned_edge || !(edge_cost[e] < kInf)) continue;
      const Edge& x = edges_[e];
      std::size_t v = n;
      if (x.a == u) v = x.b;
      else if (x.b == u) v = x.a;
      if (v >= n || done[v]) continue;
      const double d = dist[u] + edge_cost[e];
      if (d < dist[v]) {
        dist[v] = d;
        via[v] = static_cast<std::uint8_t>(e);
      }
    }
  }
  if (!(dist[to] < kInf)) return RouteStatus::kNoRoute;
  // Walk back, then reverse into the route.
  std::array<std::uint8_t, world::kMaxPlaces> rev_place{};
  std::array<std::uint8_t, world::kMaxPlaces> rev_door{};
  std::size_t len = 0;
  std::size_t cur = to;
  for (std::size_t guard = 0; guard <= n; ++guard) {
    rev_place[len] = static_cast<std::uint8_t>(cur);
    rev_door[len] = cur == from ? kNoIndex : edges_[via[cur]].door;
    ++len;
    if (cur == from) break;
    const Edge& x = edges_[via[cur]];
    cur = x.a == cur ? x.b : x.a;
  }
  if (len > kMaxRoutePlaces) return RouteStatus::kTooLong;
  for (std::size_t k = 0; k < len; ++k) {
    out.places[k] = rev_place[len - 1 - k];
    out.doors[k] = rev_door[len - 1 - k];
  }
  out.doors[0] = kNoIndex;
  out.count = static_cast<std::uint8_t>(len);
  out.cost = dist[to];
  return RouteStatus::kOk;
}

RouteStatus RouteGraph::best_two(std::uint8_t from, std::uint8_t to,
                                 const std::array<world::DoorState, world::kMaxDoors>& door_state,
                                 const RouteCosts& costs, Route& best, Route& second,
                                 const std::array<double, kMaxEdges>* extra_cost_m) const noexcept {
  best = Route{};
  second = Route{};
  if (places_ == nullptr || !traversable(places_->get(from)) || !traversable(places_->get(to))) {
    return RouteStatus::kBadPlace;
  }
  std::array<double, kMaxEdges> cost{};
  for (std::size_t e = 0; e < edge_count_; ++e) {
    const Edge& x = edges_[e];
    double c = x.length_m;
    if (x.door != kNoIndex) {
      const world::Door* d = doors_->get(x.door);
      const world::DoorState s = door_state[x.door];
      c += costs.door_penalty_m;
      switch (passage_of(*d, s)) {
        case Passage::kFree:
          if (s == world::DoorState::kUnknown) c += costs.unknown_penalty_m;
          break;
        case Passage::kOpener: c += costs.opener_penalty_m; break;
        case Passage::kPerson: c += costs.critical_penalty_m; break;
        case Passage::kImpassable: c = kInf; break;
      }
    }
    if (extra_cost_m != nullptr) c += (*extra_cost_m)[e];
    cost[e] = c;
  }
  if (from == to) {
    best.places[0] = from;
    best.doors[0] = kNoIndex;
    best.count = 1;
    return RouteStatus::kOk;
  }
  const RouteStatus s = dijkstra(from, to, cost, kMaxEdges, best);
  if (s != RouteStatus::kOk) return s;
  for (std::size_t k = 1; k < best.count; ++k) {
    const std::size_t e = edge_between(best.places[k - 1], best.places[k], best.doors[k]);
    Route alt;
    if (dijkstra(from, to, cost, e, alt) != RouteStatus::kOk || alt.same_as(best)) continue;
    if (!second.valid() || alt.cost < second.cost) second = alt;
  }
  return RouteStatus::kOk;
}

}  // namespace marca::agents::planner
