// Soak test of fusion::PoseCorrector (issue 14): simulated 1 kHz operation on a slow analytic
// trajectory (exact IMU samples and strut lengths through IK, plus white noise), with a fault
// injected at a random time every 1.5-2.5 s, the fault kinds taken in shuffled rounds so each
// one occurs. Checked over the whole run:
//   - no step returns Ok with a non-finite output (fused pose, TCP, pose error, corrections);
//   - every fault is named by the status of a cycle within it (or the cycle after: a dropped
//     sample shows on the next one), except a frozen encoder that never moved the estimate
//     out of its normal error (then there was nothing to name);
//   - after each fault ends the TCP error is back within its normal error (measured over the
//     clean first seconds) within 100 ms for encoder and command faults, 1 s for IMU faults
//     and a bad reset, and it stays there until the next fault;
//   - no Ok cycle outside a fault and its recovery has an error beyond the normal error;
//   - zero heap allocations in the loop (tests/common counting allocator), RSS growth < 1 MB.
// The short form runs 60 s simulated; scripts/soak.sh sets HEXAPOSE_SOAK_SECONDS=3600.
// HEXAPOSE_SOAK_SEED (default 14) and HEXAPOSE_SOAK_FAULTS (comma-separated fault names,
// default all) select the schedule, e.g. to look at one fault kind alone.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "alloc_counter.hpp"
#include "analytic_trajectory.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace {
using namespace hexapose;
using fusion::CorrectorStatus;

enum class Fault {
  ImuNaN,         ///< NaN in one IMU channel (t, f_i or w_i) for 1-5 samples
  ImuInf,         ///< +-Inf in one IMU channel (f_i or w_i) for 1-5 samples
  EncoderNaN,     ///< NaN in one strut for 1-20 samples
  EncoderInf,     ///< Inf in one strut for 1-20 samples
  CommandNaN,     ///< NaN in the commanded pose for 1-20 samples
  FrozenEncoder,  ///< one strut repeats its last reading for 200 ms
  DroppedImu,     ///< one cycle never reaches step (the next sample is 2 ms later)
  DuplicatedImu,  ///< the previous IMU sample again (same t) with this cycle's encoders
  TimeBackwards,  ///< t 5 ms before the previous sample
  ImuSaturation,  ///< one accelerometer axis at the sensor's range for 10-50 samples
  EncoderOutage,  ///< all six struts NaN for 50 ms
  CommandJump,    ///< the commanded pose jumps by 20 mm for 20 samples
  BadReset,       ///< reset() with unreachable lengths; the controller re-resets if asked
};
inline constexpr EnumName<Fault> kFaultNames[] = {
    {Fault::ImuNaN, "imu_nan", "imu-nan"},
    {Fault::ImuInf, "imu_inf", "imu-inf"},
    {Fault::EncoderNaN, "encoder_nan", "encoder-nan"},
    {Fault::EncoderInf, "encoder_inf", "encoder-inf"},
    {Fault::CommandNaN, "command_nan", "command-nan"},
    {Fault::FrozenEncoder, "frozen_encoder", "frozen-encoder"},
    {Fault::DroppedImu, "dropped_imu", "dropped-imu"},
    {Fault::DuplicatedImu, "duplicated_imu", "duplicated-imu"},
    {Fault::TimeBackwards, "time_backwards", "time-backwards"},
    {Fault::ImuSaturation, "imu_saturation", "imu-saturation"},
    {Fault::EncoderOutage, "encoder_outage", "encoder-outage"},
    {Fault::CommandJump, "command_jump", "command-jump"},
    {Fault::BadReset, "bad_reset", "bad-reset"},
};
HEXAPOSE_ENUM_TABLE(Fault, kFaultNames, BadReset);
constexpr int kFaultCount = static_cast<int>(kEnumCount<Fault>);

bool isImuFault(Fault f) {
  return f == Fault::ImuNaN || f == Fault::ImuInf || f == Fault::DroppedImu || f == Fault::DuplicatedImu ||
         f == Fault::TimeBackwards || f == Fault::ImuSaturation || f == Fault::BadReset;
}
/// Recovery target after the fault ends [s] (issue 14): 1 s after an IMU fault, 100 ms after
/// an encoder outage (and the other encoder and command faults).
double recoveryTarget(Fault f) { return isImuFault(f) ? 1.0 : 0.1; }

bool names(Fault f, CorrectorStatus s) {
  using S = CorrectorStatus;
  switch (f) {
    case Fault::ImuNaN:
      return s == S::ImuFault || s == S::BadTimeStep || s == S::NonFinite;  // NaN t: a bad time step
    case Fault::ImuInf:
      return s == S::ImuFault || s == S::NonFinite;
    case Fault::EncoderNaN:
    case Fault::EncoderInf:
      return s == S::StrutSkipped || s == S::ImuOnly || s == S::MeasurementRejected || s == S::EncoderFallback;
    case Fault::FrozenEncoder:
      return s == S::StrutSkipped || s == S::MeasurementRejected || s == S::EncoderFallback;
    case Fault::EncoderOutage:
      return s == S::ImuOnly || s == S::StrutSkipped || s == S::MeasurementRejected;
    case Fault::CommandNaN:
      return s == S::CommandNonFinite;
    case Fault::CommandJump:
      return s == S::CorrectionClamped;
    case Fault::DroppedImu:
      return s == S::TimeGap;
    case Fault::DuplicatedImu:
    case Fault::TimeBackwards:
      return s == S::BadTimeStep;
    case Fault::ImuSaturation:
      return s == S::ImuSaturated;
    case Fault::BadReset:
      return s != S::Ok;  // the status reset() returned
  }
  return false;
}

struct FaultEvent {
  Fault kind;
  long start = 0, end = 0;  ///< cycles [start, end)
  int channel = 0;
  bool named = false;
  double max_error = 0.0;         ///< normalised TCP error during the fault and its recovery
  double recovery = -1.0;         ///< [s] after the end until back within the normal error; -1: never
  unsigned status_seen_mask = 0;  ///< statuses seen in the window (bit per status value)
};

double residentBytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

bool outputsFinite(const fusion::CorrectorOutput& o) {
  return o.T_b_p_fused.allFinite() && o.p_b_tcp.allFinite() && o.xi_error.allFinite() &&
         o.strut_corrections.allFinite();
}

struct SoakResult {
  long cycles = 0;
  long ok_with_non_finite = 0;
  long silent_excursions = 0;  ///< Ok cycles outside fault + recovery with error beyond normal
  long first_silent_cycle = -1;
  std::size_t allocations = 0;
  double rss_growth = 0.0;
  double normal_position = 0.0, normal_rotation = 0.0;  ///< the bounds [m], [rad]
  EnumArray<CorrectorStatus, long> status_counts{};
  std::vector<FaultEvent> events;
};

/// The fault kinds to inject: all, or the comma-separated names in `only` (e.g.
/// "imu_nan,bad_reset"; the older kebab spelling is accepted). An unknown name is a test
/// failure that lists the names.
std::array<bool, kFaultCount> selectFaults(const char* only) {
  std::array<bool, kFaultCount> on;
  const bool all = only == nullptr || *only == '\0';
  on.fill(all);
  if (all) return on;
  std::string_view rest(only);
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view name = rest.substr(0, comma);
    if (const std::optional<Fault> f = parseEnum<Fault>(name)) {
      on[static_cast<int>(*f)] = true;
    } else {
      ADD_FAILURE() << "HEXAPOSE_SOAK_FAULTS: unknown fault kind '" << name << "' (one of " << enumChoices<Fault>()
                    << ")";
    }
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
  }
  return on;
}

SoakResult runSoak(double seconds, uint64_t seed, const std::array<bool, kFaultCount>& faults) {
  const Geometry g = defaultMachineToolGeometry();
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
  test::AnalyticTrajectory traj;  // slow motion: 20 mm, 2 deg-ish at 0.25 Hz
  traj.T0 = g.T_b_p_home;
  traj.amplitude = Vec3(0.02, -0.015, 0.01);
  traj.theta0 = 0.02;
  traj.frequency = 0.25;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};

  fusion::CorrectorOptions options;
  options.accel_range = 20.0;  // a +-2 g MEMS accelerometer
  options.gyro_range = 5.0;
  // Start at a turning point (velocity and rate zero): reset() starts the filter at rest.
  const double dt = 1e-3, t0 = 0.25 / traj.frequency;
  // White noise matching the filter's densities (EkfOptions defaults), encoders 1 um.
  const double sigma_f = options.ekf.accel_noise_density / std::sqrt(dt);
  const double sigma_w = options.ekf.gyro_noise_density / std::sqrt(dt);
  const double sigma_l = 1e-6;

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto uniformInt = [&](int lo, int hi) { return lo + static_cast<int>(uniform(rng) * (hi - lo + 1)) % (hi - lo + 1); };

  const long n = static_cast<long>(seconds / dt);
  const long clean_from = 1000, clean_to = 4000;  // settle 1 s, then 3 s of normal error
  // The fault schedule, made before the loop (the loop must not allocate).
  SoakResult r;
  {
    std::array<int, kFaultCount> order;
    for (int i = 0; i < kFaultCount; ++i) order[i] = i;
    int in_round = kFaultCount;
    long next = clean_to + 500;
    while (true) {
      if (in_round == kFaultCount) {
        std::shuffle(order.begin(), order.end(), rng);
        in_round = 0;
      }
      FaultEvent e;
      e.kind = static_cast<Fault>(order[in_round++]);
      if (!faults[static_cast<int>(e.kind)]) continue;
      e.start = next;
      int length = 1;
      switch (e.kind) {
        case Fault::ImuNaN:
        case Fault::ImuInf:
          length = uniformInt(1, 5);
          e.channel = e.kind == Fault::ImuNaN ? uniformInt(0, 6) : uniformInt(1, 6);  // 0 = t
          break;
        case Fault::EncoderNaN:
        case Fault::EncoderInf:
        case Fault::CommandNaN:
          length = uniformInt(1, 20);
          e.channel = uniformInt(0, 5);
          break;
        case Fault::FrozenEncoder:
          length = 200;
          e.channel = uniformInt(0, 5);
          break;
        case Fault::ImuSaturation:
          length = uniformInt(10, 50);
          e.channel = uniformInt(0, 2);
          break;
        case Fault::EncoderOutage:
          length = 50;
          break;
        case Fault::CommandJump:
          length = 20;
          e.channel = uniformInt(0, 2);
          break;
        default:
          length = 1;
      }
      e.end = e.start + length;
      if (e.end + 1100 >= n) break;
      r.events.push_back(e);
      next = e.end + 1500 + static_cast<long>(uniform(rng) * 1000.0);
    }
  }

  auto cleanInputs = [&](long k, imu::ImuSample* s, StrutLengths* l, Pose* T_true) {
    const double t = t0 + static_cast<double>(k) * dt;
    *T_true = traj.pose(t);
    *s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
    for (int a = 0; a < 3; ++a) {
      s->f_i[a] += sigma_f * normal(rng);
      s->w_i[a] += sigma_w * normal(rng);
    }
    *l = inverseKinematics(g, *T_true);
    for (int j = 0; j < 6; ++j) (*l)[j] += sigma_l * normal(rng);
  };

  fusion::PoseCorrector corrector(g, options);
  fusion::CorrectorOutput out;
  imu::ImuSample s, previous_sample;
  StrutLengths l, previous_lengths;
  Pose T_true;
  cleanInputs(0, &s, &l, &T_true);
  EXPECT_EQ(corrector.reset(s, l, g.T_b_p_home), CorrectorStatus::Ok);
  previous_sample = s;
  previous_lengths = l;

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> clean_position, clean_rotation;
  clean_position.reserve(clean_to - clean_from);
  clean_rotation.reserve(clean_to - clean_from);
  double rss_start = 0.0;
  std::size_t allocations_start = 0;
  size_t event = 0;
  long recovered_since = -1;  // cycle from which the current event's error is back within bounds

  for (long k = 1; k < n; ++k) {
    if (k == clean_to) {  // the normal error: the largest of the clean stretch, doubled
      r.normal_position = 2.0 * *std::max_element(clean_position.begin(), clean_position.end());
      r.normal_rotation = 2.0 * *std::max_element(clean_rotation.begin(), clean_rotation.end());
      rss_start = residentBytes();
      allocations_start = test::allocationCount();
    }
    cleanInputs(k, &s, &l, &T_true);
    Pose T_cmd = T_true;
    FaultEvent* e = event < r.events.size() ? &r.events[event] : nullptr;
    const bool in_fault = e != nullptr && k >= e->start && k < e->end;
    bool skip_step = false;
    if (in_fault) {
      switch (e->kind) {
        case Fault::ImuNaN:
          (e->channel == 0 ? s.t : e->channel <= 3 ? s.f_i[e->channel - 1] : s.w_i[e->channel - 4]) = nan;
          break;
        case Fault::ImuInf:
          (e->channel <= 3 ? s.f_i[e->channel - 1] : s.w_i[e->channel - 4]) = (k % 2 ? inf : -inf);
          break;
        case Fault::EncoderNaN:
          l[e->channel] = nan;
          break;
        case Fault::EncoderInf:
          l[e->channel] = inf;
          break;
        case Fault::CommandNaN:
          if (e->channel < 3) {
            T_cmd.p[e->channel] = nan;
          } else {
            T_cmd.R(e->channel - 3, 0) = nan;
          }
          break;
        case Fault::FrozenEncoder:
          l[e->channel] = previous_lengths[e->channel];
          break;
        case Fault::DroppedImu:
          skip_step = true;
          break;
        case Fault::DuplicatedImu:
          s = previous_sample;
          break;
        case Fault::TimeBackwards:
          s.t -= 5e-3;
          break;
        case Fault::ImuSaturation:
          s.f_i[e->channel] = options.accel_range * (s.f_i[e->channel] >= 0.0 ? 1.0 : -1.0);
          break;
        case Fault::EncoderOutage:
          l.setConstant(nan);
          break;
        case Fault::CommandJump:
          T_cmd.p[e->channel] += 20e-3;
          break;
        case Fault::BadReset: {
          const CorrectorStatus rs = corrector.reset(s, StrutLengths::Constant(0.1), g.T_b_p_home);
          e->status_seen_mask |= 1u << static_cast<unsigned>(rs);
          e->named = e->named || names(e->kind, rs);
          break;
        }
      }
    }
    CorrectorStatus status = CorrectorStatus::Ok;
    if (!skip_step) {
      status = corrector.step(s, l, T_cmd, &out);
      if (status == CorrectorStatus::NotInitialised) {  // what a controller does after a failed reset
        status = corrector.reset(s, l, out.T_b_p_fused.allFinite() ? out.T_b_p_fused : g.T_b_p_home);
        if (status == CorrectorStatus::Ok) status = corrector.step(s, l, T_cmd, &out);
      }
      ++r.status_counts[status];
      if (status == CorrectorStatus::Ok && !outputsFinite(out)) ++r.ok_with_non_finite;
    }
    if (!in_fault || e->kind != Fault::FrozenEncoder) previous_lengths = l;
    if (!in_fault || (e->kind != Fault::DuplicatedImu && e->kind != Fault::TimeBackwards)) previous_sample = s;

    // Errors of the published TCP against the truth.
    const Vec3 p_tcp_true = T_true.act(g.p_p_tcp);
    const double e_p = skip_step ? 0.0 : (out.p_b_tcp - p_tcp_true).norm();
    const double e_r = skip_step ? 0.0 : logSO3(T_true.R.transpose() * out.T_b_p_fused.R).norm();
    if (k >= clean_from && k < clean_to) {
      clean_position.push_back(e_p);
      clean_rotation.push_back(e_r);
      continue;
    }
    if (k < clean_to) continue;
    const bool usable = std::isfinite(e_p) && std::isfinite(e_r);
    const double normalised =
        usable ? std::max(e_p / r.normal_position, e_r / r.normal_rotation) : std::numeric_limits<double>::infinity();
    if (e != nullptr && k >= e->start && k <= e->end && !skip_step) {  // the window and the cycle after it
      e->status_seen_mask |= 1u << static_cast<unsigned>(status);
      if (e->kind != Fault::BadReset) e->named = e->named || names(e->kind, status);  // reset()'s own status names it
    }
    // Recovery bookkeeping: from the end of the fault until the next one starts.
    if (e != nullptr && k >= e->start) {
      if (!skip_step) e->max_error = std::max(e->max_error, normalised);
      if (k >= e->end) {
        if (normalised <= 1.0) {
          if (recovered_since < 0) recovered_since = k;
        } else if (!skip_step) {
          recovered_since = -1;
        }
      }
      const long next_start = event + 1 < r.events.size() ? r.events[event + 1].start : n;
      if (k + 1 == next_start) {
        if (recovered_since >= 0) e->recovery = static_cast<double>(recovered_since - e->end) * dt;
        ++event;
        recovered_since = -1;
      }
    } else if (status == CorrectorStatus::Ok && normalised > 1.0) {
      if (r.first_silent_cycle < 0) r.first_silent_cycle = k;
      ++r.silent_excursions;
    }
  }
  r.cycles = n;
  r.allocations = test::allocationCount() - allocations_start;
  r.rss_growth = residentBytes() - rss_start;
  return r;
}

void printReport(const SoakResult& r, double seconds) {
  std::printf("soak: %.0f s simulated at 1 kHz (%ld cycles), %zu faults; normal error %.2f um, %.2f urad\n", seconds,
              r.cycles, r.events.size(), r.normal_position * 1e6, r.normal_rotation * 1e6);
  std::printf("%-16s %6s %6s %14s %12s  statuses seen\n", "fault", "count", "named", "recovery max", "target");
  for (int f = 0; f < kFaultCount; ++f) {
    int count = 0, named = 0;
    double worst = 0.0;
    bool never = false;
    unsigned mask = 0;
    for (const auto& e : r.events) {
      if (static_cast<int>(e.kind) != f) continue;
      ++count;
      named += e.named;
      mask |= e.status_seen_mask;
      if (e.recovery < 0) never = true;
      worst = std::max(worst, e.recovery);
    }
    std::string seen;
    for (const CorrectorStatus s : enumValues<CorrectorStatus>())
      if (mask & (1u << static_cast<unsigned>(s))) seen += std::string(seen.empty() ? "" : ",") + toString(s);
    char recovery[32];
    std::snprintf(recovery, sizeof recovery, never ? "never" : "%.0f ms", worst * 1e3);
    std::printf("%-16s %6d %6d %14s %9.0f ms  %s\n", toString(static_cast<Fault>(f)), count, named, recovery,
                recoveryTarget(static_cast<Fault>(f)) * 1e3, seen.c_str());
  }
  std::printf("statuses:");
  for (const CorrectorStatus s : enumValues<CorrectorStatus>())
    if (r.status_counts[s] > 0) std::printf(" %s %ld", toString(s), r.status_counts[s]);
  std::printf(
      "\nOk with non-finite output: %ld; silent excursions: %ld; allocations in the loop: %zu; RSS growth: "
      "%.1f kB\n",
      r.ok_with_non_finite, r.silent_excursions, r.allocations, r.rss_growth / 1024.0);
}

TEST(CorrectorSoak, FaultsAreNamedAndRecoveredFrom) {
  const char* env = std::getenv("HEXAPOSE_SOAK_SECONDS");
  const double seconds = env != nullptr ? std::atof(env) : 60.0;
  const char* seed_env = std::getenv("HEXAPOSE_SOAK_SEED");
  const uint64_t seed = seed_env != nullptr ? std::strtoull(seed_env, nullptr, 10) : 14;
  ASSERT_GE(seconds, 30.0) << "the schedule needs at least 30 s";
  const std::array<bool, kFaultCount> faults = selectFaults(std::getenv("HEXAPOSE_SOAK_FAULTS"));
  ASSERT_TRUE(std::any_of(faults.begin(), faults.end(), [](bool on) { return on; }))
      << "HEXAPOSE_SOAK_FAULTS names no fault kind";
  const SoakResult r = runSoak(seconds, seed, faults);
  printReport(r, seconds);

  EXPECT_EQ(r.ok_with_non_finite, 0);
  EXPECT_EQ(r.silent_excursions, 0) << "first at cycle " << r.first_silent_cycle;
  EXPECT_EQ(r.allocations, 0u);
  EXPECT_LT(r.rss_growth, 1024.0 * 1024.0);
  for (int f = 0; f < kFaultCount; ++f) {
    if (!faults[f]) continue;
    EXPECT_TRUE(std::any_of(r.events.begin(), r.events.end(),
                            [&](const FaultEvent& e) { return static_cast<int>(e.kind) == f; }))
        << toString(static_cast<Fault>(f)) << " never injected";
  }
  for (const auto& e : r.events) {
    const char* name = toString(e.kind);
    const bool harmless = e.kind == Fault::FrozenEncoder && e.max_error <= 1.0;
    EXPECT_TRUE(e.named || harmless) << name << " at cycle " << e.start << " (channel " << e.channel
                                     << ") not named by any status; largest error " << e.max_error << " x normal";
    EXPECT_GE(e.recovery, 0.0) << name << " at cycle " << e.start << ": error never back within normal";
    EXPECT_LE(e.recovery, recoveryTarget(e.kind))
        << name << " at cycle " << e.start << " (channel " << e.channel << ")";
  }
}

}  // namespace
