// Monte Carlo localisation against the occupancy grid: a fixed set of particles
// moved by the odometry (with noise proportional to the motion) and weighted
// by a likelihood field (a log-likelihood per cell, precomputed from the
// grid's distance transform at configure time). Each correction costs
// particles × beams lookups, both bounded at compile time. Seeded, so runs
// repeat exactly. Parameters and their reasons in docs/world-modeller.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "marca/agents/world/world.hpp"
#include "marca/agents/world_modeller/odometry.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::world_modeller {

inline constexpr std::size_t kMaxParticles = 500;
inline constexpr std::size_t kMaxBeamsUsed = 90;

struct MclConfig {
  std::size_t particles{300};
  // Beams used per correction, evenly spread over the scan. 60: with 40 the
  // first scans after init left the estimate up to 10 cm off in some maps.
  std::size_t beams{60};
  double sigma_hit_m{0.08};  // endpoint distance noise of the likelihood field
  double z_hit{0.85};        // mixture weight of the hit model
  double z_rand{0.15};       // weight of random returns (people, closed doors, chair parts)
  double max_field_m{1.0};   // distances beyond are clipped (field built once)
  // Exponent on the beam product: beams are not independent, the full product
  // makes the weights so peaked that one particle wins every resample.
  double likelihood_exponent{0.3};
  // Motion noise (Thrun's odometry model): rot<-rot, rot<-trans, trans<-trans,
  // trans<-rot (variances per squared motion). sqrt(0.02) = 14 % of the
  // translation per scan, sqrt(0.05) = 22 % of the rotation: several times a
  // wheelchair's odometry error on a hard floor; the former 0.10 (32 %) let the
  // cloud slide along corridors, where the laser says little about that axis.
  double alpha_rot_rot{0.05};
  double alpha_rot_trans{0.02};  // rad^2 per m^2
  double alpha_trans_trans{0.02};
  double alpha_trans_rot{0.02};  // m^2 per rad^2
  // Jitter added on every correction, also when standing (keeps diversity).
  double jitter_xy_m{0.004};
  double jitter_theta_rad{0.003};
  double resample_ess_fraction{0.5};  // resample when ESS < fraction * particles
  // Roughening on resampling: each copy moves by N(0, roughening^2 * the
  // cloud's covariance), each component capped (0 = off).
  double roughening{0.3};
  double roughening_max_xy_m{0.05};
  double roughening_max_theta_rad{0.05};
  // Tempering: a correction (stage) applies only as much of its likelihood
  // as keeps this fraction of the particles effective; < resample_ess_fraction.
  double min_ess_fraction{0.2};
  // While the cloud is wide (after init, and after a tempered correction) a
  // scan is applied in this many interleaved beam subsets, resampling between
  // them: same cost as one pass (particles x beams lookups).
  std::size_t wide_stages{6};
  double min_range_m{0.05};
  // Laser mounting in the chair frame.
  double laser_x_m{0.45};
  double laser_y_m{0.0};
  double laser_yaw_rad{0.0};
  std::uint64_t seed{0x5eed'cafe'f00d'1234ULL};
};

enum class PoseQuality : std::uint8_t {
  kNotLocalised,  // no map/scan yet, or the particle cloud is spread wide
  kUncertain,     // spread above the good thresholds
  kGood,
};
[[nodiscard]] const char* to_string(PoseQuality q) noexcept;

struct PoseEstimate {
  Pose2 pose{};
  double var_x_m2{0.0};
  double var_y_m2{0.0};
  double cov_xy_m2{0.0};
  double var_theta_rad2{0.0};
  PoseQuality quality{PoseQuality::kNotLocalised};
};

// Small, fast and seedable: splitmix64 seeding a xoshiro256** generator.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) noexcept { this->seed(seed); }
  void seed(std::uint64_t s) noexcept;
  std::uint64_t next() noexcept;
  double uniform() noexcept;   // [0, 1)
  double gaussian() noexcept;  // N(0, 1), Box-Muller with the spare kept

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_{0.0};
  bool has_spare_{false};
};

struct MclCounters {
  std::uint32_t corrections{0};
  std::uint32_t resamples{0};
  std::uint32_t degenerate{0};  // every weight underflowed: weights reset to uniform
  std::uint32_t scans_rejected{0};
  std::uint32_t tempered{0};  // corrections that applied only part of the likelihood
};

class Mcl {
 public:
  Mcl() noexcept = default;
  // Off the RT path: builds the likelihood field into `field` (one float per
  // grid cell, caller-owned and kept alive). False if the grid is invalid, the
  // storage too small or the config out of range.
  [[nodiscard]] bool configure(const world::GridView& grid, std::span<float> field,
                               const MclConfig& cfg) noexcept;
  // Gaussian cloud around `mean`.
  void init(const Pose2& mean, double sigma_xy_m, double sigma_theta_rad) noexcept;
  // Odometry moved from `before` to `after` (odometry frame).
  void predict(const Pose2& before, const Pose2& after) noexcept;
  // Weights the particles by `scan`, resamples when the ESS is low.
  bool correct(const hal::LaserScan& scan) noexcept;

  [[nodiscard]] PoseEstimate estimate() const noexcept;
  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] double effective_sample_size() const noexcept;
  [[nodiscard]] const MclCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const MclConfig& config() const noexcept { return cfg_; }
  // Log-likelihood of one map-frame point (the field lookup), for tests.
  [[nodiscard]] float field_at(double x_m, double y_m) const noexcept;

 private:
  struct Particle {
    double x_m{0.0};
    double y_m{0.0};
    double theta_rad{0.0};
    double weight{0.0};
  };
  // Distance transform scratch: the offset to the nearest seed, kept in a
  // field slot during configure (see transform()).
  struct Offset {
    std::int16_t dx{0};
    std::int16_t dy{0};
  };
  static constexpr std::int16_t kFarOffset = 0x7FFF;
  static Offset load_offset(float slot) noexcept;
  static void store_offset(float& slot, Offset o) noexcept;
  void transform(bool seeds_occupied, std::int32_t far_cells) noexcept;
  double apply_weights(double beta) noexcept;
  void resample() noexcept;
  void normalise() noexcept;
  [[nodiscard]] Pose2 weighted_mean() const noexcept;

  world::GridView grid_{};
  std::span<float> field_{};
  float field_outside_{0.0f};
  double cos_yaw_{1.0};
  double sin_yaw_{0.0};
  double inv_res_{20.0};
  double width_{0.0};
  double height_{0.0};
  MclConfig cfg_{};
  std::array<Particle, kMaxParticles> p_{};
  std::array<Particle, kMaxParticles> scratch_{};
  std::size_t n_{0};
  Rng rng_{};
  bool configured_{false};
  bool initialised_{false};
  bool wide_{false};  // the next correction is progressive (see correct())
  MclCounters counters_{};
};

}  // namespace marca::agents::world_modeller
