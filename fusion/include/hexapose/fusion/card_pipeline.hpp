#pragma once
/// The design card's literal pipeline (paper sections 3 and 5, issue 8's `card_pipeline`
/// row): six-axis strapdown of the IMU on the upper platform with per-axis bias removal, the
/// paper's velocity reconstruction, eqs. (8)-(9) (imu/reconstruct.hpp), applied per base axis
/// to the position and to the attitude drift between rests, and the reconstructed pose as the
/// seed of the Newton forward kinematics of the six encoder lengths.
///
///   1. Start: T_b_p(0) = FK(encoders[0]) from the geometry's home (the record starts at rest).
///   2. Bias: the zero-input record's (options.bias, when given), or per axis from the first
///      rest: b_g = mean w_i, b_a = mean f_i - R_b_i(0)^T (-g_b).
///   3. Strapdown (imu::strapdownStep) over the whole record with that bias.
///   4. Move windows: from the commanded poses (the controller knows when it commands a move),
///      each window runs from the last commanded-still sample before a move to `settle_s`
///      after the move's command ends (the platform rings on after its command). Rests are
///      what lies outside the windows.
///   5. Per window and base axis, eq. (8)-(9) on (t, v_b_i, p_b_i): v(0) = v(T) = 0 known, the
///      position relative to the window's start, which carries the previous rest's value. The
///      attitude drift likewise: (8)-(9) on (t, omega_b, phi) with omega_b = R_b_i (w_i - b_g)
///      and phi = Log(R_b_i(t) R_b_i(t_b)^T) (the gyro's drift rate is the velocity's analogue;
///      rest means omega = 0). Over a rest the pose is held (v = 0, omega = 0).
///   6. T_b_p_seed = T_b_i T_p_i^-1 seeds forwardKinematics(encoders[k]); where it does not
///      converge the encoder FK seeded by the previous solution is used (counted).
/// The result is the paper's system: the IMU's pose is only the seed, so where the Newton
/// solve converges the row is the encoder FK's solution, found in fewer iterations.
#include <span>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/imu_types.hpp"
#include "hexapose/imu/strapdown.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fusion {

struct CardPipelineOptions {
  /// Length of the first rest the bias is taken from [s] (the record must start at rest).
  double initial_rest_s = 0.2;
  /// Bias from the zero-input record (imu fit), instead of the first rest.
  bool bias_given = false;
  imu::ImuBias bias;
  /// A commanded pose that moves by less than these between samples is still [m], [rad].
  double still_position = 1e-9, still_rotation = 1e-9;
  /// The window extends this far beyond the end of a move's command [s] (servo lag, ringing).
  double settle_s = 0.3;
  FkOptions fk;
  bool isValid(std::string* why) const;
};

enum class CardPipelineStatus {
  Ok,
  TooShort,       ///< fewer than 3 samples, or shorter than the initial rest
  SizeMismatch,   ///< imu, encoders and commanded of different lengths
  NonFinite,      ///< NaN or Inf in the IMU record or the first encoder sample
  BadTime,        ///< time not strictly increasing
  StartFkFailed,  ///< FK of the first encoder sample did not converge
  InvalidOptions,
};
inline constexpr EnumName<CardPipelineStatus> kCardPipelineStatusNames[] = {
    {CardPipelineStatus::Ok, "ok"},
    {CardPipelineStatus::TooShort, "too_short"},
    {CardPipelineStatus::SizeMismatch, "size_mismatch"},
    {CardPipelineStatus::NonFinite, "non_finite"},
    {CardPipelineStatus::BadTime, "bad_time"},
    {CardPipelineStatus::StartFkFailed, "start_fk_failed"},
    {CardPipelineStatus::InvalidOptions, "invalid_options"},
};
HEXAPOSE_ENUM_TABLE(CardPipelineStatus, kCardPipelineStatusNames, InvalidOptions);
using ::hexapose::toString;

struct CardPipelineResult {
  CardPipelineStatus status = CardPipelineStatus::InvalidOptions;
  std::string message;               ///< one line when not Ok
  std::vector<Pose> T_b_p_seed;      ///< the reconstructed strapdown pose, one per sample
  std::vector<Pose> T_b_p;           ///< the Newton FK of the encoders seeded by it, one per sample
  std::vector<Pose> T_b_p_raw;       ///< the strapdown pose without reconstruction (for comparison)
  imu::ImuBias bias;                 ///< bias removed
  std::vector<std::size_t> windows;  ///< move windows as pairs begin, end (inclusive)
  double mean_fk_iterations = 0.0;   ///< Newton steps from the seed
  int fk_fallbacks = 0;              ///< samples where the seeded FK did not converge
  bool ok() const { return status == CardPipelineStatus::Ok; }
};

/// Runs the card's pipeline over a record (all spans of one length; imu.t strictly
/// increasing). Allocates its outputs; never throws.
CardPipelineResult cardPipeline(const Geometry& geometry, std::span<const imu::ImuSample> imu,
                                std::span<const StrutLengths> encoders, std::span<const Pose> T_b_p_commanded,
                                const CardPipelineOptions& options = {});

}  // namespace hexapose::fusion
