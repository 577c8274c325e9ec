// VFH+ steps: primary polar histogram -> binary (hysteresis) -> masked
// (turning circles) -> valleys -> candidates -> cost.
#include "marca/agents/navigational/vfh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace marca::agents::navigational {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kSectorRad = 2.0 * kPi / static_cast<double>(kVfhSectors);

double wrap(double a) noexcept {
  // Bounded: inputs are a few turns at most.
  for (int k = 0; k < 8 && a > kPi; ++k) a -= 2.0 * kPi;
  for (int k = 0; k < 8 && a <= -kPi; ++k) a += 2.0 * kPi;
  return a;
}

double sector_distance(std::size_t a, std::size_t b) noexcept {
  const std::size_t d = a > b ? a - b : b - a;
  return static_cast<double>(std::min(d, kVfhSectors - d));
}
}  // namespace

double VfhPlus::sector_angle(std::size_t k) noexcept {
  return -kPi + (static_cast<double>(k) + 0.5) * kSectorRad;
}

std::size_t VfhPlus::sector_of(double angle_rad) noexcept {
  const double a = wrap(angle_rad) + kPi;
  const auto k = static_cast<std::size_t>(std::floor(a / kSectorRad));
  return std::min(k, kVfhSectors - 1);
}

void VfhPlus::reset() noexcept {
  wide_ = Histogram{};
  narrow_ = Histogram{};
  previous_rad_ = 0.0;
}

void VfhPlus::build(const hal::LaserScan& scan, double r_rs, double slack_rad, double speed_mps,
                    Histogram& h) const noexcept {
  h.polar.fill(0.0);
  // Turning circles of the mask (VFH+ step 3), centres at (0, +-r) from the
  // robot centre; a slow chair turns on the spot and masks nothing.
  const double r_turn = std::fabs(speed_mps) / cfg_.omega_max_rad_s;
  double phi_left = kPi;    // free going left up to here
  double phi_right = -kPi;  // free going right down to here

  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  for (std::size_t i = 0; i < n; ++i) {
    const float rr = scan.ranges_m[i];
    if (!std::isfinite(rr) || static_cast<double>(rr) < cfg_.min_range_m || rr >= scan.range_max_m) continue;
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(i) * static_cast<double>(scan.angle_increment_rad);
    // The return relative to the VFH centre of the chair.
    const double px = cfg_.laser_x_m - cfg_.center_x_m + static_cast<double>(rr) * std::cos(a);
    const double py = static_cast<double>(rr) * std::sin(a);
    const double d = std::hypot(px, py);
    if (d >= cfg_.d_max_m) continue;
    const double m = cfg_.d_max_m - d;
    const double beta = std::atan2(py, px);
    // Enlargement angle gamma = asin(r_rs / d): the chair is a point afterwards.
    const double gamma = d <= r_rs ? kPi / 2.0 : std::asin(r_rs / d);
    const std::size_t lo = sector_of(beta - gamma);
    const std::size_t span = static_cast<std::size_t>(std::ceil(2.0 * gamma / kSectorRad)) + 1;
    for (std::size_t k = 0; k <= span && k < kVfhSectors; ++k) {
      const std::size_t s = (lo + k) % kVfhSectors;
      if (std::fabs(wrap(sector_angle(s) - beta)) <= gamma + slack_rad) {
        h.polar[s] = std::max(h.polar[s], m);
      }
    }
    if (m > cfg_.tau_high && r_turn > 0.0) {
      const double dl = std::hypot(px, py - r_turn);
      const double dr = std::hypot(px, py + r_turn);
      if (beta > 0.0 && dl < r_turn + r_rs) phi_left = std::min(phi_left, beta);
      if (beta < 0.0 && dr < r_turn + r_rs) phi_right = std::max(phi_right, beta);
    }
  }

  for (std::size_t k = 0; k < kVfhSectors; ++k) {
    const double ang = sector_angle(k);
    if (std::fabs(ang) > cfg_.fov_half_rad) {
      h.binary[k] = true;  // unseen is not free
    } else if (h.polar[k] > cfg_.tau_high) {
      h.binary[k] = true;
    } else if (h.polar[k] < cfg_.tau_low) {
      h.binary[k] = false;
    }  // else: keep the previous value (hysteresis)
    h.masked[k] = h.binary[k] || ang > phi_left || ang < phi_right;
  }
}

VfhPlus::Choice VfhPlus::choose(const Histogram& h, double goal_rad) const noexcept {
  // Valleys: runs of free sectors (the rear is never free, so no wrap-around).
  Choice out;
  const std::size_t goal_k = sector_of(goal_rad);
  const std::size_t ahead_k = sector_of(0.0);
  const std::size_t prev_k = sector_of(previous_rad_);
  double best_cost = 1e18;
  std::size_t k = 0;
  while (k < kVfhSectors) {
    if (h.masked[k]) { ++k; continue; }
    const std::size_t kr = k;
    while (k < kVfhSectors && !h.masked[k]) ++k;
    const std::size_t kl = k - 1;
    ++out.valleys;
    std::array<std::size_t, 3> cand{};
    std::size_t nc = 0;
    const std::size_t width = kl - kr + 1;
    if (width > cfg_.wide_valley) {
      cand[nc++] = kr + cfg_.wide_valley / 2;
      cand[nc++] = kl - cfg_.wide_valley / 2;
      if (goal_k > cand[0] && goal_k < cand[1]) cand[nc++] = goal_k;
    } else {
      cand[nc++] = (kr + kl) / 2;
    }
    for (std::size_t c = 0; c < nc; ++c) {
      ++out.candidates;
      const double cost = cfg_.mu_goal * sector_distance(cand[c], goal_k) +
                          cfg_.mu_heading * sector_distance(cand[c], ahead_k) +
                          cfg_.mu_previous * sector_distance(cand[c], prev_k);
      if (cost < best_cost) {
        best_cost = cost;
        out.ok = true;
        out.sector = cand[c];
        // A narrow valley's candidate is its middle (an even width has it on
        // a sector border); in a wide one, the candidate at the goal sector
        // steers at the goal itself, not the sector centre.
        if (width <= cfg_.wide_valley) {
          out.direction_rad = 0.5 * (sector_angle(kr) + sector_angle(kl));
        } else {
          out.direction_rad = cand[c] == goal_k ? wrap(goal_rad) : sector_angle(cand[c]);
        }
      }
    }
  }
  if (out.ok) out.goal_gap_rad = std::fabs(wrap(out.direction_rad - goal_rad));
  return out;
}

VfhResult VfhPlus::step(const hal::LaserScan& scan, double goal_rad, double speed_mps) noexcept {
  VfhResult out;
  // The full histogram marks every sector the enlarged interval touches; the
  // narrow one, VFH+'s own rule, the sectors whose centre lies in it (its
  // radius keeps 5 cm beyond the half width).
  build(scan, cfg_.robot_radius_m + cfg_.safety_m, kSectorRad / 2.0, speed_mps, wide_);
  Choice c = choose(wide_, goal_rad);
  const Histogram* used = &wide_;
  if (cfg_.narrow_radius_m > 0.0 && cfg_.narrow_radius_m < cfg_.robot_radius_m + cfg_.safety_m) {
    // The fallback's histogram is kept every step, so its hysteresis is
    // current when it is needed.
    build(scan, cfg_.narrow_radius_m, 0.0, speed_mps, narrow_);
    const Choice n = choose(narrow_, goal_rad);
    if (n.ok && n.goal_gap_rad <= cfg_.narrow_max_goal_gap_rad &&
        (!c.ok || c.goal_gap_rad - n.goal_gap_rad >= cfg_.narrow_gain_rad)) {
      c = n;
      used = &narrow_;
      out.narrow = true;
    }
  }
  out.valleys = c.valleys;
  out.candidates = c.candidates;
  if (!c.ok) {
    previous_rad_ = 0.0;
    return out;  // no free direction: stand still
  }
  out.ok = true;
  out.direction_rad = c.direction_rad;
  previous_rad_ = out.direction_rad;
  // Speed falls with the obstacle density along the chosen direction and with the turn.
  const double density = std::min(used->polar[c.sector], cfg_.d_max_m) / cfg_.d_max_m;
  const double turn = std::min(1.0, std::fabs(out.direction_rad) / (kPi / 2.0));
  out.v_mps = cfg_.v_max_mps * (1.0 - density) * (1.0 - turn);
  if (out.narrow) out.v_mps = std::min(out.v_mps, cfg_.narrow_v_max_mps);
  out.omega_rad_s = std::clamp(cfg_.k_omega * out.direction_rad, -cfg_.omega_max_rad_s, cfg_.omega_max_rad_s);
  return out;
}

}  // namespace marca::agents::navigational
