// Monte Carlo localisation: motion model, likelihood-field correction,
// low-variance resampling, and the distance transform built at configure time.
#include "marca/agents/world_modeller/localiser.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>

namespace marca::agents::world_modeller {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::uint64_t rotl(std::uint64_t x, int k) noexcept {
  return (x << k) | (x >> (64 - k));
}

}  // namespace

const char* to_string(PoseQuality q) noexcept {
  switch (q) {
    case PoseQuality::kNotLocalised:
      return "not-localised";
    case PoseQuality::kUncertain:
      return "uncertain";
    case PoseQuality::kGood:
      return "good";
  }
  return "not-localised";
}

void Rng::seed(std::uint64_t s) noexcept {
  for (std::uint64_t& w : s_) {
    s += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    w = z ^ (z >> 31);
  }
  has_spare_ = false;
}

std::uint64_t Rng::next() noexcept {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() noexcept {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

double Rng::gaussian() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  if (u1 < 1e-300) u1 = 1e-300;
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

bool Mcl::configure(const world::GridView& grid, std::span<float> field,
                    const MclConfig& cfg) noexcept {
  configured_ = false;
  if (!grid.valid() || field.size() < grid.size()) return false;
  if (cfg.particles == 0 || cfg.particles > kMaxParticles || cfg.beams == 0 ||
      cfg.beams > kMaxBeamsUsed || !(cfg.sigma_hit_m > 0.0) || !(cfg.z_hit > 0.0) ||
      !(cfg.z_rand > 0.0) || !(cfg.max_field_m > 0.0) || !(cfg.likelihood_exponent > 0.0) ||
      !(cfg.roughening >= 0.0) || !(cfg.min_ess_fraction >= 0.0) ||
      !(cfg.min_ess_fraction < cfg.resample_ess_fraction) || cfg.wide_stages == 0) {
    return false;
  }
  grid_ = grid;
  field_ = field.first(grid.size());
  cos_yaw_ = std::cos(grid.origin_yaw_rad);
  sin_yaw_ = std::sin(grid.origin_yaw_rad);
  inv_res_ = 1.0 / grid.resolution_m;
  width_ = static_cast<double>(grid.width);
  height_ = static_cast<double>(grid.height);
  cfg_ = cfg;
  rng_.seed(cfg.seed);
  n_ = cfg.particles;

  // Likelihood field: per cell, the log-likelihood of a beam ending in it, from
  // the distance between the cell's centre and the wall SURFACE (the faces
  // between occupied and free cells, where a beam stops), in free space and
  // inside obstacles alike. So the field is symmetric about every face: the
  // free cell and the wall cell either side of it both lie half a cell from
  // it. (The field used to be the centre-to-centre distance to the nearest
  // occupied cell: 0 over the whole wall and one cell next to it. It rated an
  // endpoint beyond the face, anywhere inside a thick wall, better than one on
  // the face, so each wall in view pulled the estimate towards itself; with
  // the 270-degree field of view looking ahead the pulls summed to a bias of
  // ~4 cm ahead along the heading, standing or moving.)
  const std::uint32_t w = grid.width;
  const std::uint32_t h = grid.height;
  const double max_cells = cfg.max_field_m * inv_res_;
  // Offsets beyond this are "far" (the distance is clipped anyway); a cell within
  // the clip gets its seed through a neighbour within far_cells, so this is exact.
  const std::int32_t far_cells =
      static_cast<std::int32_t>(std::min(std::ceil(max_cells) + 4.0, 30000.0));
  // Distance -> log-likelihood of a beam ending there.
  const double two_s2 = 2.0 * cfg.sigma_hit_m * cfg.sigma_hit_m;
  auto lp = [&](double d_m) {
    const double dd = std::min(d_m, cfg.max_field_m);
    return static_cast<float>(std::log(cfg.z_hit * std::exp(-dd * dd / two_s2) + cfg.z_rand));
  };
  for (int pass = 0; pass < 2; ++pass) {
    // pass 0: seeds are the occupied cells, the free cells get their distance;
    // pass 1: seeds are the free cells, the occupied cells get their depth.
    const bool seeds_occupied = pass == 0;
    transform(seeds_occupied, far_cells);
    for (std::uint32_t r = 0; r < h; ++r) {
      for (std::uint32_t c = 0; c < w; ++c) {
        if (grid.occupied(c, r) == seeds_occupied) continue;  // a seed: not this pass's cell
        float& slot = field_[static_cast<std::size_t>(r) * w + c];
        const Offset o = load_offset(slot);
        double d_cells = max_cells;
        if (o.dx != kFarOffset) {
          // Centre of this cell to the nearest point of the seed cell's square.
          const double ex = std::max(std::abs(static_cast<double>(o.dx)) - 0.5, 0.0);
          const double ey = std::max(std::abs(static_cast<double>(o.dy)) - 0.5, 0.0);
          d_cells = std::min(std::sqrt(ex * ex + ey * ey), max_cells);
        }
        slot = lp(d_cells * grid.resolution_m);
      }
    }
  }
  field_outside_ = lp(cfg.max_field_m);
  configured_ = true;
  initialised_ = false;
  return true;
}

Mcl::Offset Mcl::load_offset(float slot) noexcept {
  std::uint32_t u = 0;
  std::memcpy(&u, &slot, sizeof u);
  return {static_cast<std::int16_t>(u & 0xFFFFu), static_cast<std::int16_t>(u >> 16)};
}

void Mcl::store_offset(float& slot, Offset o) noexcept {
  const std::uint32_t u = static_cast<std::uint32_t>(static_cast<std::uint16_t>(o.dx)) |
                          (static_cast<std::uint32_t>(static_cast<std::uint16_t>(o.dy)) << 16);
  std::memcpy(&slot, &u, sizeof u);
}

void Mcl::transform(bool seeds_occupied, std::int32_t far_cells) noexcept {
  // Vector propagation (Danielsson's 8SSEDT): every non-seed cell keeps the
  // offset to its nearest seed, packed in its own field slot (two int16), so no
  // extra storage; a seed's offset is (0, 0) without being stored. Two raster
  // passes, each forward then back along the row. Near-exact (the rare
  // misses are a fraction of a cell).
  const std::int32_t w = static_cast<std::int32_t>(grid_.width);
  const std::int32_t h = static_cast<std::int32_t>(grid_.height);
  const Offset far{kFarOffset, kFarOffset};
  auto is_seed = [&](std::int32_t c, std::int32_t r) {
    return grid_.occupied(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r)) ==
           seeds_occupied;
  };
  auto slot = [&](std::int32_t c, std::int32_t r) -> float& {
    return field_[static_cast<std::size_t>(r) * grid_.width + static_cast<std::size_t>(c)];
  };
  auto offset = [&](std::int32_t c, std::int32_t r) -> Offset {
    return is_seed(c, r) ? Offset{0, 0} : load_offset(slot(c, r));
  };
  auto norm2 = [](Offset o) {
    return o.dx == kFarOffset
               ? std::numeric_limits<std::int64_t>::max()
               : static_cast<std::int64_t>(o.dx) * o.dx + static_cast<std::int64_t>(o.dy) * o.dy;
  };
  // Cell (c, r) takes neighbour (c + kx, r + ky)'s seed when it is nearer.
  auto relax = [&](std::int32_t c, std::int32_t r, std::int32_t kx, std::int32_t ky) {
    const std::int32_t nc = c + kx;
    const std::int32_t nr = r + ky;
    if (nc < 0 || nr < 0 || nc >= w || nr >= h) return;
    const Offset n = offset(nc, nr);
    if (n.dx == kFarOffset) return;
    const std::int32_t dx = n.dx + kx;
    const std::int32_t dy = n.dy + ky;
    if (std::abs(dx) > far_cells || std::abs(dy) > far_cells) return;
    const Offset cand{static_cast<std::int16_t>(dx), static_cast<std::int16_t>(dy)};
    float& s = slot(c, r);
    if (norm2(cand) < norm2(load_offset(s))) store_offset(s, cand);
  };
  for (std::int32_t r = 0; r < h; ++r) {
    for (std::int32_t c = 0; c < w; ++c) {
      if (!is_seed(c, r)) store_offset(slot(c, r), far);
    }
  }
  for (std::int32_t r = 0; r < h; ++r) {
    for (std::int32_t c = 0; c < w; ++c) {
      if (is_seed(c, r)) continue;
      relax(c, r, -1, 0);
      relax(c, r, 0, -1);
      relax(c, r, -1, -1);
      relax(c, r, 1, -1);
    }
    for (std::int32_t c = w; c-- > 0;) {
      if (!is_seed(c, r)) relax(c, r, 1, 0);
    }
  }
  for (std::int32_t r = h; r-- > 0;) {
    for (std::int32_t c = w; c-- > 0;) {
      if (is_seed(c, r)) continue;
      relax(c, r, 1, 0);
      relax(c, r, 0, 1);
      relax(c, r, 1, 1);
      relax(c, r, -1, 1);
    }
    for (std::int32_t c = 0; c < w; ++c) {
      if (!is_seed(c, r)) relax(c, r, -1, 0);
    }
  }
}

void Mcl::init(const Pose2& mean, double sigma_xy_m, double sigma_theta_rad) noexcept {
  const double wgt = 1.0 / static_cast<double>(n_ == 0 ? 1 : n_);
  for (std::size_t i = 0; i < n_; ++i) {
    p_[i].x_m = mean.x_m + sigma_xy_m * rng_.gaussian();
    p_[i].y_m = mean.y_m + sigma_xy_m * rng_.gaussian();
    p_[i].theta_rad = wrap_angle(mean.theta_rad + sigma_theta_rad * rng_.gaussian());
    p_[i].weight = wgt;
  }
  initialised_ = n_ > 0;
  wide_ = true;
}

void Mcl::predict(const Pose2& before, const Pose2& after) noexcept {
  if (!initialised_) return;
  const Pose2 d = relative(before, after);
  double trans = std::hypot(d.x_m, d.y_m);
  double rot1 = trans < 1e-4 ? 0.0 : std::atan2(d.y_m, d.x_m);
  if (d.x_m < 0.0 && trans >= 1e-4) {  // reversing: a backward translation, not a half turn
    trans = -trans;
    rot1 = wrap_angle(rot1 + std::numbers::pi);
  }
  const double rot2 = wrap_angle(d.theta_rad - rot1);
  const double t2 = trans * trans;
  const double s_rot1 = std::sqrt(cfg_.alpha_rot_rot * rot1 * rot1 + cfg_.alpha_rot_trans * t2);
  const double s_trans =
      std::sqrt(cfg_.alpha_trans_trans * t2 + cfg_.alpha_trans_rot * (rot1 * rot1 + rot2 * rot2));
  const double s_rot2 = std::sqrt(cfg_.alpha_rot_rot * rot2 * rot2 + cfg_.alpha_rot_trans * t2);
  for (std::size_t i = 0; i < n_; ++i) {
    Particle& q = p_[i];
    const double r1 = rot1 + s_rot1 * rng_.gaussian();
    const double tr = trans + s_trans * rng_.gaussian();
    const double r2 = rot2 + s_rot2 * rng_.gaussian();
    const double heading = q.theta_rad + r1;
    q.x_m += tr * std::cos(heading);
    q.y_m += tr * std::sin(heading);
    q.theta_rad = wrap_angle(heading + r2);
  }
}

float Mcl::field_at(double x_m, double y_m) const noexcept {
  // GridView::to_cell inlined with the rotation cached: this is the inner loop.
  const double dx = x_m - grid_.origin_x_m;
  const double dy = y_m - grid_.origin_y_m;
  const double gx = (cos_yaw_ * dx + sin_yaw_ * dy) * inv_res_;
  const double gy = (-sin_yaw_ * dx + cos_yaw_ * dy) * inv_res_;
  if (!(gx >= 0.0) || !(gy >= 0.0) || gx >= width_ || gy >= height_) return field_outside_;
  return field_[static_cast<std::size_t>(gy) * grid_.width + static_cast<std::size_t>(gx)];
}

bool Mcl::correct(const hal::LaserScan& scan) noexcept {
  if (!configured_ || !initialised_ || scan.beam_count == 0 ||
      scan.beam_count > hal::LaserScan::kMaxBeams || !std::isfinite(scan.angle_min_rad) ||
      !std::isfinite(scan.angle_increment_rad)) {
    ++counters_.scans_rejected;
    return false;
  }
  // The beams used, in the chair frame: evenly spread over the whole scan
  // (beam j of n at the centre of its 1/n of the field of view), endpoints of
  // valid returns only (a "no return" says little in a likelihood field).
  std::array<double, kMaxBeamsUsed> bx{};
  std::array<double, kMaxBeamsUsed> by{};
  std::size_t used = 0;
  const std::size_t picks = std::min<std::size_t>(cfg_.beams, scan.beam_count);
  const double cl = std::cos(cfg_.laser_yaw_rad);
  const double sl = std::sin(cfg_.laser_yaw_rad);
  for (std::size_t j = 0; j < picks; ++j) {
    const std::size_t k = ((2 * j + 1) * scan.beam_count) / (2 * picks);
    const double range = static_cast<double>(scan.ranges_m[k]);
    if (!std::isfinite(range) || range < cfg_.min_range_m ||
        range >= static_cast<double>(scan.range_max_m)) {
      continue;
    }
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(k) * static_cast<double>(scan.angle_increment_rad);
    const double lx = range * std::cos(a);
    const double ly = range * std::sin(a);
    bx[used] = cfg_.laser_x_m + cl * lx - sl * ly;
    by[used] = cfg_.laser_y_m + sl * lx + cl * ly;
    ++used;
  }
  if (used < 3) {
    ++counters_.scans_rejected;
    return false;
  }
  ++counters_.corrections;
  for (std::size_t i = 0; i < n_; ++i) {
    Particle& q = p_[i];
    q.x_m += cfg_.jitter_xy_m * rng_.gaussian();
    q.y_m += cfg_.jitter_xy_m * rng_.gaussian();
    q.theta_rad = wrap_angle(q.theta_rad + cfg_.jitter_theta_rad * rng_.gaussian());
  }
  // Progressive correction while the cloud is wide (after init, or while the
  // last correction had to be tempered): the beams are applied in `stages`
  // interleaved subsets, resampling (and roughening) between them, so the
  // particles move towards the peak within one scan. The same particles x
  // beams lookups as a single stage.
  const std::size_t stages = wide_ ? std::clamp<std::size_t>(cfg_.wide_stages, 1, used / 3) : 1;
  const double target = cfg_.min_ess_fraction * static_cast<double>(n_);
  bool tempered = false;
  for (std::size_t stage = 0; stage < stages; ++stage) {
    // Per particle: the log prior weight (in p_.weight) and the subset's
    // log-likelihood (in scratch_.weight, free until resample() runs).
    for (std::size_t i = 0; i < n_; ++i) {
      Particle& q = p_[i];
      const double c = std::cos(q.theta_rad);
      const double s = std::sin(q.theta_rad);
      double sum = 0.0;
      for (std::size_t b = stage; b < used; b += stages) {
        sum += static_cast<double>(
            field_at(q.x_m + c * bx[b] - s * by[b], q.y_m + s * bx[b] + c * by[b]));
      }
      q.weight = std::log(std::max(q.weight, 1e-300));
      scratch_[i].weight = cfg_.likelihood_exponent * sum;
    }
    // Tempering: when the full likelihood would leave fewer than
    // min_ess_fraction * particles effective (a cloud much wider than the
    // likelihood), only the largest fraction beta of it that keeps them is
    // applied (bisection), the rest dropped: the next scan brings it again.
    // Resampling and roughening meanwhile fill the likely region with
    // particles, so the cloud converges onto the likelihood's peak instead of
    // collapsing onto the few best particles of the wide cloud.
    if (apply_weights(1.0) < target) {
      tempered = true;
      ++counters_.tempered;
      double lo = 0.0;
      double hi = 1.0;
      for (int it = 0; it < 8; ++it) {  // beta to 1/256
        const double mid = 0.5 * (lo + hi);
        if (apply_weights(mid) >= target) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      (void)apply_weights(lo);
    }
    for (std::size_t i = 0; i < n_; ++i) p_[i].weight = scratch_[i].x_m;
    normalise();
    if (stage + 1 < stages) resample();
  }
  wide_ = tempered;
  if (effective_sample_size() < cfg_.resample_ess_fraction * static_cast<double>(n_)) resample();
  return true;
}

double Mcl::apply_weights(double beta) noexcept {
  // Normalised weights for log prior + beta * log-likelihood, into scratch_.x_m;
  // returns their effective sample size.
  double max_lw = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n_; ++i) {
    max_lw = std::max(max_lw, p_[i].weight + beta * scratch_[i].weight);
  }
  double total = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double w = std::exp(p_[i].weight + beta * scratch_[i].weight - max_lw);
    scratch_[i].x_m = w;
    total += w;
  }
  if (!(total > 0.0) || !std::isfinite(total)) return 0.0;
  double sq = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    scratch_[i].x_m /= total;
    sq += scratch_[i].x_m * scratch_[i].x_m;
  }
  return sq > 0.0 ? 1.0 / sq : 0.0;
}

void Mcl::normalise() noexcept {
  double total = 0.0;
  for (std::size_t i = 0; i < n_; ++i) total += p_[i].weight;
  if (!(total > 0.0) || !std::isfinite(total)) {
    ++counters_.degenerate;
    for (std::size_t i = 0; i < n_; ++i) p_[i].weight = 1.0 / static_cast<double>(n_);
    return;
  }
  for (std::size_t i = 0; i < n_; ++i) p_[i].weight /= total;
}

double Mcl::effective_sample_size() const noexcept {
  double sq = 0.0;
  for (std::size_t i = 0; i < n_; ++i) sq += p_[i].weight * p_[i].weight;
  return sq > 0.0 ? 1.0 / sq : 0.0;
}

Pose2 Mcl::weighted_mean() const noexcept {
  // Weighted; theta about its circular mean.
  double mx = 0.0;
  double my = 0.0;
  double sc = 0.0;
  double ss = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    mx += p_[i].weight * p_[i].x_m;
    my += p_[i].weight * p_[i].y_m;
    sc += p_[i].weight * std::cos(p_[i].theta_rad);
    ss += p_[i].weight * std::sin(p_[i].theta_rad);
  }
  return {mx, my, std::atan2(ss, sc)};
}

void Mcl::resample() noexcept {
  ++counters_.resamples;
  // The cloud's spread before resampling (weighted; theta about its circular
  // mean): the roughening below scales with it.
  const Pose2 mean = weighted_mean();
  const double mx = mean.x_m;
  const double my = mean.y_m;
  const double mt = mean.theta_rad;
  // Covariance, lower triangle: xx, yx, yy, tx, ty, tt.
  double cxx = 0.0, cyx = 0.0, cyy = 0.0, ctx = 0.0, cty = 0.0, ctt = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double w = p_[i].weight;
    const double dx = p_[i].x_m - mx;
    const double dy = p_[i].y_m - my;
    const double dt = wrap_angle(p_[i].theta_rad - mt);
    cxx += w * dx * dx;
    cyx += w * dy * dx;
    cyy += w * dy * dy;
    ctx += w * dt * dx;
    cty += w * dt * dy;
    ctt += w * dt * dt;
  }
  const double step = 1.0 / static_cast<double>(n_);
  const double r = rng_.uniform() * step;
  double c = p_[0].weight;
  std::size_t i = 0;
  for (std::size_t m = 0; m < n_; ++m) {
    const double u = r + static_cast<double>(m) * step;
    while (u > c && i + 1 < n_) {
      ++i;
      c += p_[i].weight;
    }
    scratch_[m] = p_[i];
    scratch_[m].weight = step;
  }
  for (std::size_t m = 0; m < n_; ++m) p_[m] = scratch_[m];
  // Roughening (a regularised particle filter): each copy moves by a normal
  // draw of roughening^2 times the cloud's covariance, so the copies of a few
  // winners spread over the region they stand for instead of staying stacked
  // on the winners. Without it a cloud that has collapsed a few centimetres off
  // (the best of a wide initial cloud) only moves by the small fixed jitter
  // while the chair stands; with it the filter keeps following the likelihood
  // peak. The jitter scales with the spread: wide clouds explore, a converged
  // one hardly moves.
  const double k = cfg_.roughening;
  if (!(k > 0.0)) return;
  // Cholesky of the covariance (regularised: a collapsed cloud is singular).
  const double eps = 1e-12;
  const double l11 = std::sqrt(std::max(cxx, 0.0) + eps);
  const double l21 = cyx / l11;
  const double l22 = std::sqrt(std::max(cyy - l21 * l21, 0.0) + eps);
  const double l31 = ctx / l11;
  const double l32 = (cty - l31 * l21) / l22;
  const double l33 = std::sqrt(std::max(ctt - l31 * l31 - l32 * l32, 0.0) + eps);
  const double cap_xy = cfg_.roughening_max_xy_m;
  const double cap_t = cfg_.roughening_max_theta_rad;
  for (std::size_t m = 0; m < n_; ++m) {
    const double e1 = rng_.gaussian();
    const double e2 = rng_.gaussian();
    const double e3 = rng_.gaussian();
    const double jx = std::clamp(k * l11 * e1, -cap_xy, cap_xy);
    const double jy = std::clamp(k * (l21 * e1 + l22 * e2), -cap_xy, cap_xy);
    const double jt = std::clamp(k * (l31 * e1 + l32 * e2 + l33 * e3), -cap_t, cap_t);
    p_[m].x_m += jx;
    p_[m].y_m += jy;
    p_[m].theta_rad = wrap_angle(p_[m].theta_rad + jt);
  }
}

PoseEstimate Mcl::estimate() const noexcept {
  PoseEstimate e;
  if (!initialised_) return e;
  e.pose = weighted_mean();
  const double mx = e.pose.x_m;
  const double my = e.pose.y_m;
  for (std::size_t i = 0; i < n_; ++i) {
    const double dx = p_[i].x_m - mx;
    const double dy = p_[i].y_m - my;
    const double dt = wrap_angle(p_[i].theta_rad - e.pose.theta_rad);
    e.var_x_m2 += p_[i].weight * dx * dx;
    e.var_y_m2 += p_[i].weight * dy * dy;
    e.cov_xy_m2 += p_[i].weight * dx * dy;
    e.var_theta_rad2 += p_[i].weight * dt * dt;
  }
  const double sxy = std::sqrt(std::max(e.var_x_m2, e.var_y_m2));
  const double sth = std::sqrt(e.var_theta_rad2);
  if (counters_.corrections == 0 || sxy > 0.5) {
    e.quality = PoseQuality::kNotLocalised;
  } else if (sxy < 0.10 && sth < 0.087) {
    e.quality = PoseQuality::kGood;
  } else {
    e.quality = PoseQuality::kUncertain;
  }
  return e;
}

}  // namespace marca::agents::world_modeller
