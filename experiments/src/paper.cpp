#include "hexapose/experiments/paper.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hexapose/imu/fir.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "hexapose/imu/sensor_tuning.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose::experiments {
namespace {

constexpr std::array<const char*, 12> kTerms = {
    "scale_factor", "cross_axis", "misalignment", "noise",     "bias_instability", "random_walk",
    "drift",        "band_limit", "adc",          "vibration", "backlash",         "encoder_resolution"};

/// Sums of squares of one row's error over the runs.
struct RowSums {
  double all = 0.0, end = 0.0, high = 0.0, rest = 0.0;
  size_t all_n = 0, runs = 0, high_n = 0, rest_n = 0;

  // Adds one run's error e: all samples, the end, the band above the split (e minus its
  // zero-phase low-pass, edges dropped) and the final rest.
  void add(const std::vector<double>& e, const imu::FirFilter& low_pass, size_t rest_from, std::vector<double>* low) {
    for (double v : e) all += v * v;
    all_n += e.size();
    end += e.back() * e.back();
    ++runs;
    low->resize(e.size());
    if (imu::applyZeroPhase(low_pass, e, *low).ok()) {
      const size_t m = low_pass.delaySamples();
      for (size_t k = m; k + m < e.size(); ++k) {
        const double h = e[k] - (*low)[k];
        high += h * h;
        ++high_n;
      }
    }
    for (size_t k = rest_from; k < e.size(); ++k) {
      rest += e[k] * e[k];
      ++rest_n;
    }
  }
  static double rms(double sum, size_t n) {
    return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
  }
  void fill(PaperRow* row) const {
    row->rms_m = rms(all, all_n);
    row->end_rms_m = rms(end, runs);
    row->high_rms_m = rms(high, high_n);
    row->rest_rms_m = rms(rest, rest_n);
  }
};

PaperResult failed(PaperStatus status, std::string message) {
  PaperResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::span<const char* const> ablationTerms() { return kTerms; }

bool ablateTerm(std::string_view term, sim::StrutBedScenario* s) {
  imu::SensorModel& m = s->accelerometer;
  imu::AxisErrors& e = m.axis[0];
  if (term == "scale_factor") {
    m.scale_misalignment.diagonal().setZero();
  } else if (term == "cross_axis") {
    const Eigen::Vector3d d = m.scale_misalignment.diagonal();
    m.scale_misalignment = d.asDiagonal();
  } else if (term == "misalignment") {
    m.mount_rotation.setZero();
  } else if (term == "noise") {
    e.white_density = 0.0;
  } else if (term == "bias_instability") {
    e.bias_instability = 0.0;
  } else if (term == "random_walk") {
    e.random_walk = 0.0;
  } else if (term == "drift") {
    e.drift_c1 = 0.0;
  } else if (term == "band_limit") {
    m.band_limit_hz = 0.0;
  } else if (term == "adc") {
    m.voltage.adc_bits = 0;
    m.quantisation = 0.0;
  } else if (term == "vibration") {
    s->vibration.clear();
  } else if (term == "backlash") {
    s->encoder.backlash = 0.0;
  } else if (term == "encoder_resolution") {
    s->encoder.resolution = 0.0;
  } else {
    return false;
  }
  return true;
}

bool PaperOptions::isValid(std::string* why) const {
  const auto fail = [why](const char* text) {
    if (why) *why = text;
    return false;
  };
  if (runs < 1 || runs > 1000) return fail("runs: expected 1..1000");
  if (!(power_on_window_s > 0.0) || !std::isfinite(power_on_window_s)) return fail("power_on_window_s: expected > 0");
  if (!(band_split_hz > 0.0) || !std::isfinite(band_split_hz)) return fail("band_split_hz: expected > 0");
  return true;
}

PaperZeroInput paperZeroInput(const sim::StrutBedScenario& s, uint64_t seed) {
  const sim::ZeroInputRecord zero = sim::simulateZeroInput(
      s.accelerometer, imu::Vec3(0, 0, s.gravity), s.zero_input_duration, s.zero_input_rate_hz, sim::runSeed(seed, -1));
  PaperZeroInput out;
  out.t = zero.t;
  out.a.resize(zero.t.size());
  for (size_t i = 0; i < out.a.size(); ++i) out.a[i] = zero.value[i].x();
  return out;
}

double powerOnZero(const PaperZeroInput& zero, double window_s) {
  if (zero.a.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  size_t n = 0;
  for (; n < zero.t.size() && zero.t[n] < window_s; ++n) sum += zero.a[n];
  return n == 0 ? zero.a.front() : sum / static_cast<double>(n);
}

double encoderSigma(const sim::StrutBedScenario& s) {
  return std::sqrt(s.encoder.resolution * s.encoder.resolution / 12.0 + 0.25 * s.encoder.backlash * s.encoder.backlash);
}

std::vector<std::string> PaperFirstRun::columns() const {
  return {"t",      "v_true",   "x_true", "v_none",     "v_linear",        "v_full",
          "x_none", "x_linear", "x_full", "x_smoother", "x_encoder_aided", "x_encoder"};
}

std::vector<const std::vector<double>*> PaperFirstRun::series() const {
  return {&t,      &v_true,   &x_true, &v_none,     &v_linear,        &v_full,
          &x_none, &x_linear, &x_full, &x_smoother, &x_encoder_aided, &x_encoder};
}

PaperResult runPaper(const sim::StrutBedScenario& s, const imu::BiasModel& bias_model, double static_zero,
                     const PaperOptions& o) {
  std::string why;
  if (!o.isValid(&why)) return failed(PaperStatus::InvalidInput, why);
  if (!s.isValid(&why)) return failed(PaperStatus::InvalidInput, "scenario: " + why);
  if (!std::isfinite(static_zero)) return failed(PaperStatus::InvalidInput, "the static zero is not finite");

  imu::FirFilter low_pass;
  {
    imu::FirDesignOptions f;
    f.sample_rate_hz = s.sample_rate_hz;
    f.cutoff_hz = o.band_split_hz;
    f.transition_hz = 0.5 * o.band_split_hz;
    f.stopband_attenuation_db = 60.0;
    const imu::FirDesignSummary d = imu::designLowPassFir(f, &low_pass);
    if (!d.ok()) return failed(PaperStatus::InvalidInput, "band-split filter: " + std::string(imu::toString(d.status)));
  }
  PaperResult result;
  result.rows = {{1, "no correction", 8.3e-3},
                 {2, "velocity reconstruction (eqs. 8-9)", 4.2e-3},
                 {3, "FIR + bias model + reconstruction", 3.4e-3},
                 {4, "smoother (Kalman + RTS, rest = zero velocity)", std::nullopt},
                 {5, "encoder-aided smoother", std::nullopt},
                 {6, "encoder alone", std::nullopt}};
  std::array<RowSums, 6> sums{};

  // Options shared by the rows: the sensor file gives the smoother's noise model and lag.
  imu::ReduceOptions base;
  imu::tuneReduceFromSensor(s.accelerometer, s.sample_rate_hz, &base);
  const double enc_sigma = std::max(encoderSigma(s), 1e-6);
  const size_t rest_from =
      static_cast<size_t>((s.rest_before + sim::Profile(s.distance, s.profile).duration() + 0.5) * s.sample_rate_hz);

  std::vector<double> x_true, a1, enc, err, low;
  for (int run = 0; run < o.runs; ++run) {
    const sim::StrutRunResult r = sim::runStrutTestBed(s, o.seed, run);
    if (!r.summary.ok()) {
      return failed(PaperStatus::SimulationFailed, "run " + std::to_string(run + 1) + ": " + r.summary.message);
    }
    const size_t n = r.t.size();
    x_true.resize(n);
    a1.resize(n);
    enc.resize(n);
    err.resize(n);
    for (size_t k = 0; k < n; ++k) {
      x_true[k] = r.x[k] - r.x[0];
      a1[k] = r.accel[k] - static_zero;
      enc[k] = r.encoder[k] - r.encoder[0];
    }
    imu::BiasModel bias = bias_model;
    bias.t0 -= r.time_since_power_on;  // the run's clock

    std::array<imu::ReduceResult, 5> reduced;
    for (int i = 0; i < 5; ++i) {
      imu::ReduceOptions ro = base;
      ro.filter = i >= 2;
      ro.remove_bias_model = i >= 2;
      ro.bias_model = bias;
      if (i < 3) ro.sensor_delay_s = 0.0;  // the paper's chain does not undo the response
      ro.method = i == 0 ? imu::ReconstructionMethod::None
                         : (i <= 2 ? imu::ReconstructionMethod::Linear : imu::ReconstructionMethod::Smoother);
      std::span<const double> encoder;
      if (i == 4) {
        encoder = enc;
        ro.smoother.estimate_scale_factor = true;
        ro.smoother.initial_position_sigma = 1e-3;
        ro.smoother.encoder_sigma = enc_sigma;
        ro.smoother.encoder_compliance_hz = s.mode_hz;
      }
      reduced[i] = imu::reduceMotion({r.t, i < 2 ? std::span<const double>(a1) : r.accel, encoder}, ro);
      if (!reduced[i].ok()) {
        return failed(PaperStatus::ReductionFailed,
                      "run " + std::to_string(run + 1) + ", row " + std::to_string(i + 1) + ": " + reduced[i].message);
      }
      for (size_t k = 0; k < n; ++k) err[k] = reduced[i].x[k] - x_true[k];
      sums[i].add(err, low_pass, rest_from, &low);
    }
    for (size_t k = 0; k < n; ++k) err[k] = enc[k] - x_true[k];
    sums[5].add(err, low_pass, rest_from, &low);
    if (run == 0 && o.keep_first_run) {
      result.first_run = {r.t,          r.v,          x_true,       reduced[0].v, reduced[1].v, reduced[2].v,
                          reduced[0].x, reduced[1].x, reduced[2].x, reduced[3].x, reduced[4].x, enc};
    }
  }
  for (size_t i = 0; i < sums.size(); ++i) sums[i].fill(&result.rows[i]);
  return result;
}

PaperTargets paperTargets(std::span<const PaperRow> rows) {
  PaperTargets t;
  const double r1 = rows[0].rms_m;
  t.row2_reduction = 1.0 - rows[1].rms_m / r1;
  t.row3_reduction = 1.0 - rows[2].rms_m / r1;
  t.row2_met = rows[1].rms_m <= 0.51 * r1;
  t.row3_met = rows[2].rms_m <= 0.41 * r1;
  t.row4_over_row3 = rows[3].rms_m / rows[2].rms_m;
  t.row4_met = rows[3].rms_m <= 0.5 * rows[2].rms_m;
  t.encoder_rest_rms_m = rows[5].rest_rms_m;
  t.row5_over_encoder = rows[4].rms_m / rows[5].rest_rms_m;
  t.row5_met = rows[4].rms_m <= 1.5 * rows[5].rest_rms_m;
  t.high_ratio = rows[4].high_rms_m / rows[5].high_rms_m;
  t.high_met = rows[4].high_rms_m <= 0.1 * rows[5].high_rms_m;
  return t;
}

}  // namespace hexapose::experiments
