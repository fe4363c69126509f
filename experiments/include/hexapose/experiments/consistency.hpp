#pragma once
/// Monte-Carlo consistency of the real-time estimator (issue 8): over N seeds of a hexapod
/// scenario, the average NEES of the 6-D platform pose error (position of p in b, attitude in
/// p) against the filter's own covariance, and the average NIS of each strut's scalar update,
/// with the two-sided 95 % chi-square bands of the mean of N runs. A consistent filter has
/// mean NEES 6 and mean NIS 1 inside them.
///
/// Which plant each seed runs (ConsistencyPlant):
///   Priors    the plant drawn per seed from the very priors the filter states
///             (statedPlantPriors, sim::drawPlant): truth and filter agree in distribution,
///             the honest Monte-Carlo check;
///   Drawing   the plant built exactly to the drawing, the filter's priors as stated (with the
///             IMU mount, lever arm and time offset priors zeroed): uncertainty the filter
///             carries but the plant never realises, so NEES and NIS below their bands are
///             expected there;
///   AsBuilt   the scenario's plant file (one fixed machine for every seed, not a draw).
/// The band of the mean of N runs is chi2(m N) / N, each run's time average taken as one draw
/// of its dimension m: a stated approximation (the cycles of a run are correlated; a time
/// average of a consistent filter's NEES has the mean m and a variance below 2 m, so the band
/// is, if anything, wide).
#include <cstdint>
#include <string>
#include <vector>

#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "hexapose/sim/plant_draw.hpp"

namespace hexapose::experiments {

enum class ConsistencyPlant { Priors, Drawing, AsBuilt };

/// The plant priors the corrector's options state, in the plant's terms: the machine model's
/// sigmas (compliance, inertia, CoM, damping, backlash, IMU mount, lever arm, time offset;
/// the backlash offset at reset is the filter's 0.5 b), and the IMU's constant biases with
/// the filter's initial bias sigma (PoseCorrector::reset: the machine model's where > 0, else
/// the EKF options') less the sensor's own Gauss-Markov part, which the sensor draws on top;
/// the scale / misalignment with the machine model's values and sigmas.
sim::PlantPriors statedPlantPriors(const fusion::CorrectorOptions& options, const sim::HexapodScenario& scenario);

/// The options `hexapose estimate` uses on the scenario (its drawing, no machine file), made
/// fit for the plant mode: Drawing zeroes the mount, lever arm and time offset priors; Priors
/// states the time offset as 0.5 +- 0.25 sample periods, since the plant realises lags in
/// [0, 1 period] only (the nominal 0 +- 1 ms cannot be drawn).
fusion::CorrectorOptions consistencyCorrectorOptions(const sim::HexapodScenario& scenario, ConsistencyPlant plant);

struct ConsistencyOptions {
  ConsistencyPlant plant = ConsistencyPlant::Priors;
  int seeds = 50;
  uint64_t first_seed = 1;
  double z = 1.959964;  ///< standard normal deviate of the band (two-sided 95 %)
  /// Priors only: draw the IMU's constant biases and scale / misalignment from the filter's
  /// priors (true), or keep the sensor file's fixed values (false: a cause measured apart).
  bool draw_imu = true;
  /// Priors only: draw where each drive's play stands at t = 0 (true) or start it centred.
  bool draw_backlash_offset = true;
  bool isValid(std::string* why) const;
};

/// Means over the seeds of each run's time averages.
struct ConsistencyFigures {
  int seeds = 0;
  double nees = 0.0;         ///< mean NEES of the 6-D pose
  double nees_rest = 0.0;    ///< over the stationary cycles only (PoseCorrector's rest hold)
  double nees_moving = 0.0;  ///< over the other cycles
  StrutLengths nis = StrutLengths::Zero(), nis_rest = StrutLengths::Zero(), nis_moving = StrutLengths::Zero();
  double nees_lo = 0.0, nees_hi = 0.0, nis_lo = 0.0, nis_hi = 0.0;  ///< 95 % bands of the means
  /// Mean NEES over the seeds at each cycle (cycle k of every run; runs of one scenario have one length).
  std::vector<double> nees_by_cycle;
  double rest_fraction = 0.0;  ///< of the cycles, stationary
  bool neesInside() const { return nees >= nees_lo && nees <= nees_hi; }
  bool nisInside(int k) const { return nis[k] >= nis_lo && nis[k] <= nis_hi; }
};

/// Runs the corrector with `corrector` on `options.seeds` plants of `scenario` (seeds
/// first_seed, first_seed + 1, ...). False, with why, when a simulation or a reset fails.
bool checkConsistency(const sim::HexapodScenario& scenario, const fusion::CorrectorOptions& corrector,
                      const ConsistencyOptions& options, ConsistencyFigures* figures, std::string* why);

/// Wilson-Hilferty approximation of the chi-square quantile with k degrees of freedom at the
/// standard normal deviate z.
double chiSquareQuantile(double k, double z);

}  // namespace hexapose::experiments
