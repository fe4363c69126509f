#include "hexapose/commission/identify.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <unordered_set>

#include "banded_covariance.hpp"
#include "banded_solver.hpp"
#include "hexapose/commission/chunks.hpp"
#include "hexapose/core/ensure.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "residuals.hpp"

namespace hexapose::commission {
namespace {

using detail::Sample;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string at(const char* series, size_t i) { return std::string(series) + " sample " + std::to_string(i + 1); }

/// Side of the play s_k in [-1, 1] along the motor-side lengths (the sim's encoder: the
/// reading stays put until the motor pushes one flank).
void playSides(std::vector<Sample>* samples, const Vec6& backlash) {
  Vec6 play = samples->front().motor;
  std::array<bool, 6> touched{};
  for (Sample& s : *samples) {
    for (int k = 0; k < 6; ++k) {
      const double half = 0.5 * std::max(backlash[k], 1e-9);
      const double clamped = std::clamp(play[k], s.motor[k] - half, s.motor[k] + half);
      touched[k] = touched[k] || clamped != play[k];
      play[k] = clamped;
      s.side[k] = (play[k] - s.motor[k]) / half;
      s.play_position[k] = play[k];
      s.untouched[k] = touched[k] ? 0.0 : 1.0;
    }
  }
}

/// Sample::encoder_weight: 1 / sqrt(N) on each of the N samples where a strut reads the same
/// count at the same commanded length (to 1 nm), or of a run of N identical readings, whichever
/// is larger. A reading is the motor-side length rounded to
/// the count; while the motor stands (every rest: the servo holds l_c + sag, and the platform's
/// flex does not reach the motor side) it stays bit-identical, and every rest at the same pose
/// (the commissioning's rests are all at home) reads the same count at the same motor length:
/// one quantisation error for all of them, not N independent ones of resolution / sqrt(12).
/// Weighed as N readings, the rests (half of the 60 s commissioning) fed one deterministic
/// error thousands of times into the static flex and the play (seed 4001's exact data:
/// backlash[1] +0.17 um, 20 sigma; the CoM x -1.6 mm, 6.6 sigma).
void encoderRunWeights(const std::vector<StrutLengths>& z, const std::vector<StrutLengths>& commanded,
                       std::vector<Sample>* samples) {
  const size_t n = z.size();
  for (int k = 0; k < 6; ++k) {
    std::map<std::pair<double, long long>, int> count;
    std::vector<std::pair<double, long long>> key(n);
    for (size_t i = 0; i < n; ++i) {
      key[i] = {z[i][k], std::llround(commanded[i][k] * 1e9)};
      ++count[key[i]];
    }
    // ... and a run of identical readings while the motor crosses the play (one error too).
    for (size_t i = 0; i < n;) {
      size_t j = i + 1;
      while (j < n && z[j][k] == z[i][k]) ++j;
      for (size_t q = i; q < j; ++q) {
        const double N = std::max(static_cast<double>(j - i), static_cast<double>(count[key[q]]));
        (*samples)[q].encoder_weight[k] = 1.0 / std::sqrt(N);
      }
      i = j;
    }
  }
}

/// The commanded motion, Jacobians, sag and play sides of every sample; the encoder
/// observation and the load rate when the record has encoders and IMU samples.
bool prepare(const CommissioningRecord& rec, const fusion::MachineModel& model, const std::vector<double>& filter,
             std::vector<Sample>* out, std::string* why) {
  const size_t n = rec.t.size();
  std::vector<Sample>& samples = *out;
  samples.assign(n, Sample{});
  std::vector<Pose> T(n);
  Pose seed = rec.geometry.T_b_p_home;
  for (size_t i = 0; i < n; ++i) {
    const FkSummary fk = forwardKinematics(rec.geometry, rec.commanded[i], seed, &T[i]);
    if (!fk.converged()) {
      if (why != nullptr)
        *why = "the forward kinematics of " + at("commanded", i) + " does not converge (" + toString(fk.status) + ")";
      return false;
    }
    seed = T[i];
  }
  const double dt = (rec.t.back() - rec.t.front()) / static_cast<double>(n - 1);
  for (size_t i = 0; i < n; ++i) {
    Sample& s = samples[i];
    s.t = rec.t[i];
    const detail::CommandedMotion c = detail::commandedMotion(T, i, dt);
    s.f_c = T[i].R.transpose() * (c.a_b - rec.g_b);
    s.w_c = c.w_p;
    s.dw_c = c.dw_p;
    const StrutLengths l_c = inverseKinematics(rec.geometry, T[i], nullptr, &s.J);
    const Eigen::PartialPivLU<Mat66> lu(s.J.transpose());
    s.A = lu.inverse();
    StrutLengths sag;
    fusion::sagFeedForward(model.sag, T[i], s.J, rec.g_b, &sag);
    s.motor = rec.commanded[i] + sag;
    if (!rec.encoders.empty()) s.observed = rec.encoders[i] + sag - l_c;
  }
  if (!rec.encoders.empty()) encoderRunWeights(rec.encoders, rec.commanded, &samples);
  if (rec.imu.size() == n) {
    const Mat3 R_p_i = rec.geometry.T_p_i.R;
    for (size_t i = 0; i < n; ++i) {
      const size_t a = i < 2 ? 0 : i - 2, b = std::min(n - 1, i + 2);
      Vec6 dload = Vec6::Zero();
      dload.head<3>() = R_p_i * (rec.imu[b].f_i - rec.imu[a].f_i) / (static_cast<double>(b - a) * dt);
      samples[i].load_rate = samples[i].A * dload;
    }
  }
  if (!filter.empty()) {
    for (size_t i = 0; i < n; ++i) {
      Sample& s = samples[i];
      s.f_cf.setZero();
      s.w_cf.setZero();
      s.dw_cf.setZero();
      for (size_t m = 0; m < filter.size(); ++m) {
        const Sample& src = samples[i >= m ? i - m : 0];
        s.f_cf += filter[m] * src.f_c;
        s.w_cf += filter[m] * src.w_c;
        s.dw_cf += filter[m] * src.dw_c;
      }
    }
  }
  playSides(&samples, model.backlash);
  return true;
}

/// Parameter blocks of the machine model (copied in and out of MachineModel).
struct Blocks {
  std::array<double, 6> mk{}, tau{}, backlash{};
  std::array<double, 3> G{}, cg{}, ba{}, bg{}, mount{}, lever{};
  std::array<double, 9> Sa{}, Sg{};
  std::array<double, 1> offset{};
  std::array<double, 6> initial_play{};  ///< offset of the play before each motor first reaches a flank [m]
};

/// One block's view: its data in Blocks, its value and sigma in a MachineModel.
struct BlockRef {
  const char* name;
  const char* unit;
  double* x;
  int size;
  double* value;  // in the model
  double* sigma;  // in the model's sigma
};

std::vector<BlockRef> blockRefs(Blocks& b, fusion::MachineModel& m) {
  fusion::MachineModelSigma& s = m.sigma;
  return {
      {"mass_over_stiffness", "s^2", b.mk.data(), 6, m.flex.mass_over_stiffness.data(), s.mass_over_stiffness.data()},
      {"inertia_over_mass", "m^2", b.G.data(), 3, m.flex.inertia_over_mass.data(), s.inertia_over_mass.data()},
      {"center_of_mass", "m", b.cg.data(), 3, m.flex.p_p_cg.data(), s.p_p_cg.data()},
      {"strut_damping", "s", b.tau.data(), 6, m.flex.damping_time.data(), s.damping_time.data()},
      {"backlash", "m", b.backlash.data(), 6, m.backlash.data(), s.backlash.data()},
      {"accel_bias", "m/s^2", b.ba.data(), 3, m.imu.accel_bias.data(), s.accel_bias.data()},
      {"accel_scale_misalignment", "1", b.Sa.data(), 9, m.imu.accel_scale_misalignment.data(),
       s.accel_scale_misalignment.data()},
      {"gyro_bias", "rad/s", b.bg.data(), 3, m.imu.gyro_bias.data(), s.gyro_bias.data()},
      {"gyro_scale_misalignment", "1", b.Sg.data(), 9, m.imu.gyro_scale_misalignment.data(),
       s.gyro_scale_misalignment.data()},
      {"imu_mount_rotation", "rad", b.mount.data(), 3, m.imu.mount_rotation.data(), s.mount_rotation.data()},
      {"imu_lever_arm", "m", b.lever.data(), 3, m.imu.lever_arm.data(), s.lever_arm.data()},
      {"time_offset", "s", b.offset.data(), 1, &m.imu.time_offset, &s.time_offset},
  };
}

/// The scalar name of entry i of a block: `[k]` per component; S matrices split into the
/// issue's scale factor (diagonal, `[k]`) and misalignment (`[row][col]`, row = sensing axis).
std::string scalarName(const BlockRef& b, int i, std::string* unit) {
  *unit = b.unit;
  const std::string name = b.name;
  if (b.size == 1) return name;
  if (b.size == 9) {
    const int row = i % 3, col = i / 3;  // column-major storage
    const std::string sensor = name.substr(0, name.find('_'));
    if (row == col) return sensor + "_scale_factor[" + std::to_string(row) + "]";
    return sensor + "_misalignment[" + std::to_string(row) + "][" + std::to_string(col) + "]";
  }
  return name + "[" + std::to_string(i) + "]";
}

/// (x - x0) / sigma on the entries of one block with sigma > 0.
class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(const double* x0, const double* sigma, int size) : x0_(x0, x0 + size), inv_(size) {
    for (int i = 0; i < size; ++i) inv_[i] = sigma[i] > 0.0 ? 1.0 / sigma[i] : 0.0;
    set_num_residuals(size);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const int n = static_cast<int>(x0_.size());
    for (int i = 0; i < n; ++i) r[i] = (x[0][i] - x0_[i]) * inv_[i];
    if (J != nullptr && J[0] != nullptr) {
      std::fill(J[0], J[0] + n * n, 0.0);
      for (int i = 0; i < n; ++i) J[0][i * n + i] = inv_[i];
    }
    return true;
  }

 private:
  std::vector<double> x0_, inv_;
};

/// S_a restricted to symmetric matrices (column-major 3x3 ambient, tangent: the diagonal,
/// then the (1,0), (2,0), (2,1) pairs): the gauge that gives the common rotation of the
/// accelerometer's and the gyro's axes to the mount rotation (identify.hpp).
class SymmetricManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 9; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* d, double* y) const override {
    std::copy(x, x + 9, y);
    for (int k = 0; k < 6; ++k)
      for (int e : kEntries[k])
        if (e >= 0) y[e] += d[k];
    return true;
  }
  bool PlusJacobian(const double*, double* J) const override {
    std::fill(J, J + 54, 0.0);
    for (int k = 0; k < 6; ++k)
      for (int e : kEntries[k])
        if (e >= 0) J[e * 6 + k] = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* d) const override {
    for (int k = 0; k < 6; ++k) {
      const int a = kEntries[k][0], b = kEntries[k][1];
      d[k] = b < 0 ? y[a] - x[a] : 0.5 * ((y[a] - x[a]) + (y[b] - x[b]));
    }
    return true;
  }
  bool MinusJacobian(const double*, double* J) const override {
    std::fill(J, J + 54, 0.0);
    for (int k = 0; k < 6; ++k) {
      const int a = kEntries[k][0], b = kEntries[k][1];
      if (b < 0) {
        J[k * 9 + a] = 1.0;
      } else {
        J[k * 9 + a] = J[k * 9 + b] = 0.5;
      }
    }
    return true;
  }

 private:
  static constexpr int kEntries[6][2] = {{0, -1}, {4, -1}, {8, -1}, {1, 3}, {2, 6}, {5, 7}};
};

}  // namespace

bool IdentifyOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(knot_spacing > 0.0 && knot_spacing < 0.1)) return fail("knot_spacing must be in (0, 0.1) s");
  if (imu_decimation < 1) return fail("imu_decimation must be >= 1");
  if (!(encoder_sigma > 0.0)) return fail("encoder_sigma must be > 0 m");
  if (!(encoder_resolution >= 0.0) || !std::isfinite(encoder_resolution))
    return fail("encoder_resolution must be finite and >= 0 m");
  if (!(accel_sigma.array() > 0.0).all() || !(gyro_sigma.array() > 0.0).all()) return fail("IMU sigmas must be > 0");
  if (!std::isfinite(filter_delay) || std::abs(filter_delay) > 0.05) return fail("filter_delay must be within 50 ms");
  if (!(huber > 0.0)) return fail("huber must be > 0 sigmas");
  if (max_iterations < 1 || backlash_passes < 1 || threads < 1) return fail("iterations, passes, threads >= 1");
  if (!(unobservable_ratio > 0.0 && unobservable_ratio <= 1.0)) return fail("unobservable_ratio must be in (0, 1]");
  if (!(function_tolerance > 0.0 && function_tolerance < 1.0)) return fail("function_tolerance must be in (0, 1)");
  return true;
}

bool checkRecord(const CommissioningRecord& rec, double max_encoder_gap, std::string* why) {
  const RecordSources& src = rec.sources;
  auto fail = [&](const std::string& file, const std::string& m) {
    if (why != nullptr) *why = file.empty() ? m : file + ": " + m;
    return false;
  };
  const std::string stroke_files = src.geometry.empty() ? src.commanded : src.geometry + " / " + src.commanded;
  const std::string gap_files = src.geometry.empty() ? src.encoders : src.encoders + " / " + src.geometry;
  const size_t n = rec.t.size();
  if (n < 3) return fail(src.encoders, "the record has fewer than 3 samples");
  if (rec.encoders.size() != n) {
    return fail(src.encoders, "the encoder record has " + std::to_string(rec.encoders.size()) +
                                  " samples, the commanded " + std::to_string(rec.commanded.size()) + ", the clock " +
                                  std::to_string(n) + ": they must match");
  }
  if (rec.commanded.size() != n) {
    return fail(src.commanded, "the commanded record has " + std::to_string(rec.commanded.size()) +
                                   " samples, the encoders " + std::to_string(n) + ": they must match");
  }
  if (rec.imu.size() != n) {
    return fail(src.imu, "the IMU record has " + std::to_string(rec.imu.size()) + " samples, the encoders " +
                             std::to_string(n) + ": they must match");
  }
  const double dt = (rec.t.back() - rec.t.front()) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) return fail(src.encoders, "the clock does not advance");
  if (rec.t.back() - rec.t.front() < 1.0) return fail(src.encoders, "the record is shorter than 1 s");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(rec.t[i]) || std::abs(rec.t[i] - (rec.t.front() + dt * static_cast<double>(i))) > 0.01 * dt) {
      return fail(src.encoders, at("encoder clock", i) + " at t = " + std::to_string(rec.t[i]) +
                                    " s is not on the uniform " + std::to_string(dt) + " s grid");
    }
    if (std::abs(rec.imu[i].t - rec.t[i]) > 0.01 * dt) {
      return fail(src.imu, at("IMU", i) + " is stamped t = " + std::to_string(rec.imu[i].t) + " s, the encoders " +
                               std::to_string(rec.t[i]) + " s: the records must share one clock");
    }
    if (!rec.encoders[i].allFinite()) return fail(src.encoders, at("encoder", i) + " is not finite");
    if (!rec.commanded[i].allFinite()) return fail(src.commanded, at("commanded", i) + " is not finite");
    if (!rec.imu[i].f_i.allFinite() || !rec.imu[i].w_i.allFinite())
      return fail(src.imu, at("IMU", i) + " is not finite");
    if (const unsigned bad = strokeViolations(rec.geometry, rec.commanded[i])) {
      int k = 0;
      while (!(bad & (1u << k))) ++k;
      return fail(stroke_files, at("commanded", i) + " puts strut " + std::to_string(k + 1) + " at " +
                                    std::to_string(rec.commanded[i][k]) + " m, outside the geometry's stroke [" +
                                    std::to_string(rec.geometry.strut_min) + ", " +
                                    std::to_string(rec.geometry.strut_max) + "] m");
    }
    for (int k = 0; k < 6; ++k) {
      const double gap = std::abs(rec.encoders[i][k] - rec.commanded[i][k]);
      if (!(gap <= max_encoder_gap)) {
        return fail(gap_files, at("encoder", i) + " of strut " + std::to_string(k + 1) + " is " +
                                   std::to_string(gap * 1e3) + " mm from its commanded length (more than " +
                                   std::to_string(max_encoder_gap * 1e3) +
                                   " mm): the records and the geometry do not belong together");
      }
    }
  }
  return true;
}

CommissioningRecord recordFromSeries(const Geometry& geometry, std::vector<imu::ImuSample> imu,
                                     std::vector<StrutLengths> encoders, std::vector<StrutLengths> commanded,
                                     const RecordSources& sources) {
  CommissioningRecord r;
  r.sources = sources;
  r.geometry = geometry;
  r.g_b =
      imu::gravityInBase(geometry.site.latitude_rad, geometry.site.height_m, geometry.R_level_b, geometry.site.gravity);
  r.t.reserve(imu.size());
  for (const imu::ImuSample& s : imu) r.t.push_back(s.t);
  r.imu = std::move(imu);
  r.encoders = std::move(encoders);
  r.commanded = std::move(commanded);
  return r;
}

namespace {
std::string jsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
}  // namespace

DisplayUnit displayUnit(const std::string& name, const std::string& unit) {
  auto starts = [&](const char* prefix) { return name.rfind(prefix, 0) == 0; };
  if (starts("backlash")) return {1e6, "um"};
  if (starts("mass_over_stiffness")) return {1e6, "us^2"};
  if (starts("strut_damping") || name == "time_offset") return {1e6, "us"};
  if (starts("center_of_mass") || starts("imu_lever_arm")) return {1e3, "mm"};
  if (starts("imu_mount_rotation")) return {1e3, "mrad"};
  if (starts("accel_bias")) return {1e6 / 9.80665, "ug"};
  if (starts("gyro_bias")) return {180.0 / M_PI * 3600.0, "deg/h"};
  if (unit == "1") return {1e6, "ppm"};
  return {1.0, unit};
}

std::string parametersJson(const std::vector<ParameterReport>& parameters, const std::vector<ParameterReport>* truth) {
  std::string js = "[\n";
  for (size_t i = 0; i < parameters.size(); ++i) {
    const ParameterReport& p = parameters[i];
    js += "  {\"name\": \"" + p.name + "\", \"unit\": \"" + p.unit + "\", \"nominal\": " + jsonNumber(p.nominal) +
          ", \"estimate\": " + jsonNumber(p.estimate) + ", \"sigma\": " + jsonNumber(p.sigma) +
          ", \"white_sigma\": " + jsonNumber(p.observable ? p.white_sigma : p.sigma) +
          ", \"observable\": " + (p.observable ? "true" : "false");
    if (truth != nullptr && i < truth->size()) js += ", \"truth\": " + jsonNumber((*truth)[i].estimate);
    if (p.bootstrap) {
      const ParameterReport::Bootstrap& b = *p.bootstrap;
      js += ", \"bootstrap\": {\"fit_estimate\": " + jsonNumber(b.fit_estimate) +
            ", \"fit_sigma\": " + jsonNumber(b.fit_sigma) + ", \"bias\": " + jsonNumber(b.bias) +
            ", \"spread\": " + jsonNumber(b.spread) + ", \"corrected\": " + (b.corrected ? "true" : "false") + "}";
    }
    js += i + 1 < parameters.size() ? "},\n" : "}\n";
  }
  return js + "]\n";
}

DeviationSpline DeviationSpline::covering(double t_first, double t_last, double h) {
  DeviationSpline s;
  s.h = h;
  s.t0 = t_first - 2.0 * h;
  const size_t n = static_cast<size_t>(std::ceil((t_last - s.t0) / h)) + 4;
  s.control.assign(n, Vec6::Zero());
  return s;
}

Vec6 DeviationSpline::value(double t) const {
  const double x = (t - t0) / h;
  const long last = static_cast<long>(control.size()) - 4;
  const long j = std::clamp(static_cast<long>(std::floor(x)), 0L, last);
  double b[4], db[4], ddb[4];
  detail::basis(x - static_cast<double>(j), b, db, ddb);
  Vec6 v = Vec6::Zero();
  for (int m = 0; m < 4; ++m) v += b[m] * control[static_cast<size_t>(j + m)];
  return v;
}

std::vector<ParameterReport> flattenModel(const fusion::MachineModel& model) {
  fusion::MachineModel m = model;
  Blocks b;
  std::vector<ParameterReport> out;
  for (const BlockRef& r : blockRefs(b, m)) {
    for (int i = 0; i < r.size; ++i) {
      ParameterReport p;
      p.name = scalarName(r, i, &p.unit);
      p.nominal = p.estimate = p.fitted = r.value[i];
      p.prior_sigma = p.sigma = p.fitted_sigma = p.white_sigma = r.sigma[i];
      out.push_back(p);
    }
  }
  return out;
}

void setFlatParameter(fusion::MachineModel* model, size_t index, double value, double sigma) {
  Blocks b;
  size_t first = 0;
  for (const BlockRef& r : blockRefs(b, *model)) {
    const size_t size = static_cast<size_t>(r.size);
    if (index < first + size) {
      r.value[index - first] = value;
      r.sigma[index - first] = sigma;
      return;
    }
    first += size;
  }
  HEXAPOSE_ENSURE(false, "setFlatParameter: index beyond the model's parameters");
}

namespace {

struct Problem {
  std::vector<Sample> samples;
  DeviationSpline spline;
  std::vector<std::array<double, 6>> control;
  Blocks blocks;
  int bandwidth = 4;  ///< control points one residual reaches, minus 1
};

size_t encoderSegment(const DeviationSpline& s, double t, double* u) {
  const double x = (t - s.t0) / s.h;
  const long j = std::clamp(static_cast<long>(std::floor(x)), 0L, static_cast<long>(s.control.size()) - 4);
  *u = x - static_cast<double>(j);
  return static_cast<size_t>(j);
}

size_t imuWindow(const DeviationSpline& s, double t_motion) {
  const long j = static_cast<long>(std::floor((t_motion - s.t0) / s.h - 0.5));
  return static_cast<size_t>(std::clamp(j, 0L, static_cast<long>(s.control.size()) - 5));
}

/// Whether the IMU residuals filter the whole prediction (FilteredImuResidual).
bool fullFilter(const IdentifyOptions& o) { return !o.imu_filter.empty() && o.band_limit == BandLimitModel::Filtered; }

/// The record's sample period (uniform) [s].
double recordPeriod(const CommissioningRecord& rec) {
  return (rec.t.back() - rec.t.front()) / static_cast<double>(rec.t.size() - 1);
}

/// What both IMU residuals (plain and filtered) take for sample i: the commanded series, the
/// sample's time and measurement, the spline window from control point `first`, the IMU
/// mount and the sigmas.
template <class Residual>
Residual imuResidualAtSample(const std::vector<Sample>& samples, const CommissioningRecord& rec, size_t i,
                             const DeviationSpline& s, size_t first, const IdentifyOptions& o) {
  Residual r;
  r.cmd = samples.data();
  r.n = samples.size();
  r.t_first = rec.t.front();
  r.dt = recordPeriod(rec);
  r.t = rec.t[i];
  r.window_start = s.t0 + static_cast<double>(first) * s.h;
  r.h = s.h;
  r.f_meas = rec.imu[i].f_i;
  r.w_meas = rec.imu[i].w_i;
  r.R_i_p = rec.geometry.T_p_i.R.transpose();
  r.inv_sigma_f = o.accel_sigma.cwiseInverse();
  r.inv_sigma_w = o.gyro_sigma.cwiseInverse();
  return r;
}

detail::ImuResidual imuResidual(const std::vector<Sample>& samples, const CommissioningRecord& rec, size_t i,
                                const DeviationSpline& s, size_t window, const IdentifyOptions& o) {
  auto r = imuResidualAtSample<detail::ImuResidual>(samples, rec, i, s, window, o);
  r.filter_delay = o.filter_delay;
  return r;
}

/// The filtered IMU residual of sample i: its window of control points (first index, count).
detail::FilteredImuResidual filteredResidual(const std::vector<Sample>& samples, const CommissioningRecord& rec,
                                             size_t i, const DeviationSpline& s, double time_offset,
                                             const IdentifyOptions& o, size_t* first) {
  const double span = static_cast<double>(o.imu_filter.size() - 1) * recordPeriod(rec);
  const int K = static_cast<int>(std::ceil(span / s.h)) + 6;
  const long j = static_cast<long>(std::floor((rec.t[i] - time_offset - span - s.t0) / s.h - 1.0));
  *first = static_cast<size_t>(std::clamp(j, 0L, static_cast<long>(s.control.size()) - K));
  auto r = imuResidualAtSample<detail::FilteredImuResidual>(samples, rec, i, s, *first, o);
  r.K = K;
  r.filter = &o.imu_filter;
  return r;
}

/// The parameter pointers of a filtered IMU residual.
std::vector<double*> filteredParameters(std::vector<std::array<double, 6>>& control, size_t first, int K, Blocks& b) {
  std::vector<double*> p;
  for (int q = 0; q < K; ++q) p.push_back(control[first + static_cast<size_t>(q)].data());
  for (double* x :
       {b.ba.data(), b.Sa.data(), b.bg.data(), b.Sg.data(), b.mount.data(), b.lever.data(), b.offset.data()})
    p.push_back(x);
  return p;
}

/// IMU residual of sample i at unit sigmas (prediction = measurement - residual).
void imuResidualAt(const std::vector<Sample>& samples, const CommissioningRecord& rec, size_t i,
                   const DeviationSpline& s, std::vector<std::array<double, 6>>& control, Blocks& b,
                   double window_offset, const IdentifyOptions& o, double out[6]) {
  IdentifyOptions unit = o;
  unit.accel_sigma.setOnes();
  unit.gyro_sigma.setOnes();
  if (fullFilter(o)) {
    size_t first;
    const detail::FilteredImuResidual r = filteredResidual(samples, rec, i, s, window_offset, unit, &first);
    const std::vector<double*> p = filteredParameters(control, first, r.K, b);
    r(p.data(), out);
    return;
  }
  const size_t w = imuWindow(s, rec.t[i] - o.filter_delay - window_offset);
  const detail::ImuResidual r = imuResidual(samples, rec, i, s, w, unit);
  r(control[w].data(), control[w + 1].data(), control[w + 2].data(), control[w + 3].data(), control[w + 4].data(),
    b.ba.data(), b.Sa.data(), b.bg.data(), b.Sg.data(), b.mount.data(), b.lever.data(), b.offset.data(), out);
}

void toBlocks(const fusion::MachineModel& model, Blocks* b) {
  fusion::MachineModel m = model;
  for (const BlockRef& r : blockRefs(*b, m)) std::copy(r.value, r.value + r.size, r.x);
}

}  // namespace

void synthesizeRecord(CommissioningRecord* rec, const fusion::MachineModel& truth, const DeviationSpline& deviation,
                      const IdentifyOptions& options) {
  const size_t n = rec->t.size();
  std::vector<Sample> samples;
  rec->encoders.clear();
  rec->imu.assign(n, imu::ImuSample{});
  for (size_t i = 0; i < n; ++i) rec->imu[i].t = rec->t[i];
  std::string why;
  prepare(*rec, truth, options.imu_filter, &samples, &why);
  Blocks b;
  toBlocks(truth, &b);
  std::vector<std::array<double, 6>> control(deviation.control.size());
  for (size_t j = 0; j < control.size(); ++j) Eigen::Map<Vec6>(control[j].data()) = deviation.control[j];
  for (size_t i = 0; i < n; ++i) {
    CommissioningRecord& r = *rec;
    r.imu[i].f_i.setZero();
    r.imu[i].w_i.setZero();
    double out[6];
    imuResidualAt(samples, r, i, deviation, control, b, truth.imu.time_offset, options, out);
    for (int k = 0; k < 3; ++k) {
      rec->imu[i].f_i[k] = -out[k];
      rec->imu[i].w_i[k] = -out[3 + k];
    }
  }
  // The encoders: the load rate needs the IMU just made.
  prepare(*rec, truth, options.imu_filter, &samples, &why);
  rec->encoders.resize(n);
  for (size_t i = 0; i < n; ++i) {
    double u;
    const size_t j = encoderSegment(deviation, rec->t[i], &u);
    const detail::EncoderResidual e{&samples[i], deviation.h, u, 1.0, options.load_angular_acceleration};
    double out[6];
    e(control[j].data(), control[j + 1].data(), control[j + 2].data(), control[j + 3].data(), b.mk.data(), b.G.data(),
      b.cg.data(), b.tau.data(), b.backlash.data(), b.initial_play.data(), out);
    // out = observed - prediction with observed = 0 + sag - l_c; z = l_c - sag + prediction.
    const Vec6 prediction = -Eigen::Map<const Vec6>(out);
    const Vec6 sag = samples[i].motor - rec->commanded[i];
    rec->encoders[i] = rec->commanded[i] - sag + prediction;
  }
}

namespace {

/// The fit of one record in the tangent spaces of its free parameter blocks (for
/// identifyInChunks): the blocks (blockRefs indices), d ambient / d tangent of each (constant:
/// every manifold here is linear), the fit minus the start, the information (the inverse of the
/// joint covariance, the spline and the initial play marginalised) and the priors' share of it.
struct Linearisation {
  std::vector<size_t> refs;
  std::vector<Eigen::MatrixXd> plus;
  Eigen::VectorXd delta;
  Eigen::MatrixXd information, prior_information;
  Eigen::MatrixXd excess;  ///< Lambda (Cov - Lambda^-1) Lambda: the quantisation's correlation (0 without)
  Blocks start;
};

/// The encoders' quantisation as CorrelatedRows (IdentifyOptions::encoder_resolution): per
/// strut an AR(1) error of variance resolution^2 / 12 along the samples, rho = exp(-|travel| /
/// resolution) of the play's encoder side between successive samples (1 at rest: one error for
/// the whole rest), the rest of encoder_sigma^2 white; the run weights, when on, scale it.
detail::CorrelatedRows quantisationRows(const std::vector<Sample>& samples,
                                        const std::vector<ceres::ResidualBlockId>& blocks,
                                        const IdentifyOptions& options) {
  detail::CorrelatedRows c;
  c.blocks = blocks;
  c.rows = 6;
  const double res = options.encoder_resolution;
  const double share = res * res / 12.0 / (options.encoder_sigma * options.encoder_sigma);
  c.correlated_share = share;
  c.white_share = std::max(0.0, 1.0 - share);
  const size_t n = samples.size();
  c.rho.assign(6 * n, 0.0);
  if (options.quantisation_correlation == QuantisationCorrelation::Travel) {
    for (size_t i = 1; i < n; ++i)
      for (int k = 0; k < 6; ++k) {
        const double travel = samples[i].play_position[k] - samples[i - 1].play_position[k];
        c.rho[6 * i + static_cast<size_t>(k)] = std::exp(-std::abs(travel) / res);
      }
  } else {
    // exp(-|x_i - x_j| / resolution) between any two samples is Markov along the sorted x.
    c.order.assign(6, std::vector<int>(n));
    for (int k = 0; k < 6; ++k) {
      std::vector<int>& o = c.order[static_cast<size_t>(k)];
      for (size_t i = 0; i < n; ++i) o[i] = static_cast<int>(i);
      std::stable_sort(o.begin(), o.end(), [&](int a, int b) {
        return samples[static_cast<size_t>(a)].play_position[k] < samples[static_cast<size_t>(b)].play_position[k];
      });
      for (size_t q = 1; q < n; ++q) {
        const double d = samples[static_cast<size_t>(o[q])].play_position[k] -
                         samples[static_cast<size_t>(o[q - 1])].play_position[k];
        c.rho[6 * q + static_cast<size_t>(k)] = std::exp(-d / res);
      }
    }
  }
  if (options.weigh_encoder_runs) {
    c.scale.resize(6 * samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
      for (int k = 0; k < 6; ++k) c.scale[6 * i + static_cast<size_t>(k)] = samples[i].encoder_weight[k];
  }
  return c;
}

std::string quantisationNote(const IdentifyOptions& options, bool with) {
  char text[200];
  if (with) {
    std::snprintf(text, sizeof text, "sigmas with the encoders' quantisation (%.3g m counts) correlated in %s",
                  options.encoder_resolution,
                  options.quantisation_correlation == QuantisationCorrelation::Travel ? "each strut's travel"
                                                                                      : "each strut's position");
  } else {
    std::snprintf(text, sizeof text,
                  "note: no encoder resolution known: the sigmas treat the encoder residuals as white noise "
                  "(too small where a strut rests)");
  }
  return text;
}

/// Writes `values` and their ambient sigmas (per blockRefs entry; used when have_cov) into
/// result->model and result->parameters; a parameter whose sigma is not below
/// unobservable_ratio times its prior's is reported at its prior.
void writeReport(Blocks& values, const std::vector<std::vector<double>>& sig,
                 const std::vector<std::vector<double>>& sig_white, bool have_cov, const fusion::MachineModel& prior,
                 const IdentifyOptions& options, IdentifyResult* result) {
  fusion::MachineModel& model = result->model;
  model = prior;
  fusion::MachineModel prior_model = prior;
  Blocks prior_view;
  const std::vector<BlockRef> out_refs = blockRefs(values, model);
  const std::vector<BlockRef> prior_out = blockRefs(prior_view, prior_model);
  result->parameters.clear();
  for (size_t r = 0; r < out_refs.size(); ++r) {
    const BlockRef& ref = out_refs[r];
    for (int i = 0; i < ref.size; ++i) {
      ParameterReport p;
      p.name = scalarName(ref, i, &p.unit);
      p.nominal = prior_out[r].value[i];
      p.prior_sigma = prior_out[r].sigma[i];
      p.fitted = ref.x[i];
      p.fitted_sigma = have_cov && !sig[r].empty() ? sig[r][static_cast<size_t>(i)] : p.prior_sigma;
      p.white_sigma = have_cov && !sig_white[r].empty() ? sig_white[r][static_cast<size_t>(i)] : p.prior_sigma;
      // Observability is the information's (the white sigma), not the noise model's: the
      // quantisation's correlation changes the sigmas, never which parameters are estimated.
      p.observable = p.prior_sigma > 0.0 && have_cov && p.white_sigma < options.unobservable_ratio * p.prior_sigma;
      p.estimate = p.observable ? p.fitted : p.nominal;
      p.sigma = p.observable ? p.fitted_sigma : p.prior_sigma;
      ref.value[i] = p.estimate;
      ref.sigma[i] = p.sigma;
      result->parameters.push_back(p);
    }
  }
  model.source = "identified";
}

IdentifyResult identifyOne(const CommissioningRecord& rec, const fusion::MachineModel& prior,
                           const IdentifyOptions& options, Linearisation* lin) {
  const auto start = Clock::now();
  IdentifyResult result;
  result.model = prior;
  Problem P;
  if (!prepare(rec, prior, options.imu_filter, &P.samples, &result.message)) return result;
  P.spline = DeviationSpline::covering(rec.t.front(), rec.t.back(), options.knot_spacing);
  P.control.assign(P.spline.control.size(), std::array<double, 6>{});
  toBlocks(prior, &P.blocks);
  {
    Eigen::Map<Mat3> S_a(P.blocks.Sa.data());
    S_a = (0.5 * (S_a + S_a.transpose())).eval();
  }
  Blocks prior_blocks;
  toBlocks(prior, &prior_blocks);
  fusion::MachineModel prior_copy = prior;
  const std::vector<BlockRef> refs = blockRefs(P.blocks, prior_copy);
  fusion::MachineModel prior_copy2 = prior;
  const std::vector<BlockRef> prior_refs = blockRefs(prior_blocks, prior_copy2);

  ceres::Problem::Options popt;
  popt.enable_fast_removal = false;
  ceres::Problem problem(popt);
  const size_t n = rec.t.size();
  ceres::LossFunction* loss = new ceres::HuberLoss(options.huber);
  const double inv_enc = 1.0 / options.encoder_sigma;
  Blocks& b = P.blocks;
  std::vector<ceres::ResidualBlockId> encoder_blocks;
  encoder_blocks.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    double u;
    const size_t j = encoderSegment(P.spline, rec.t[i], &u);
    auto* cost = new detail::EncoderCost(
        detail::EncoderResidual{&P.samples[i], P.spline.h, u, inv_enc, options.load_angular_acceleration,
                                options.weigh_encoder_runs ? P.samples[i].encoder_weight : Vec6::Ones()});
    encoder_blocks.push_back(problem.AddResidualBlock(
        cost, loss, P.control[j].data(), P.control[j + 1].data(), P.control[j + 2].data(), P.control[j + 3].data(),
        b.mk.data(), b.G.data(), b.cg.data(), b.tau.data(), b.backlash.data(), b.initial_play.data()));
  }
  for (size_t i = 0; i < n; i += static_cast<size_t>(options.imu_decimation)) {
    if (fullFilter(options)) {
      size_t first;
      const detail::FilteredImuResidual r =
          filteredResidual(P.samples, rec, i, P.spline, prior.imu.time_offset, options, &first);
      auto* cost = new detail::FilteredImuCost(r);
      P.bandwidth = std::max(P.bandwidth, r.K - 1);
      problem.AddResidualBlock(cost, loss, filteredParameters(P.control, first, r.K, b));
      continue;
    }
    const size_t w = imuWindow(P.spline, rec.t[i] - options.filter_delay - prior.imu.time_offset);
    auto* cost = new detail::ImuCost(imuResidual(P.samples, rec, i, P.spline, w, options));
    problem.AddResidualBlock(cost, loss, P.control[w].data(), P.control[w + 1].data(), P.control[w + 2].data(),
                             P.control[w + 3].data(), P.control[w + 4].data(), b.ba.data(), b.Sa.data(), b.bg.data(),
                             b.Sg.data(), b.mount.data(), b.lever.data(), b.offset.data());
  }
  // A loose prior on the deviation (1 mm, 10 mrad: far wider than any servo lag or flex)
  // keeps control points that no sample reaches from making the information singular.
  static const double kZero[6] = {0, 0, 0, 0, 0, 0};
  static const double kLoose[6] = {1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2};
  for (auto& c : P.control)
    if (problem.HasParameterBlock(c.data()))
      problem.AddResidualBlock(new PriorCost(kZero, kLoose, 6), nullptr, c.data());
  // Where each play starts is unknown (the simulator starts it centred): 0 +- b / 2.
  std::array<double, 6> initial_sigma{};
  for (int k = 0; k < 6; ++k) initial_sigma[k] = std::max(0.5 * prior.backlash[k], 1e-8);
  if (problem.HasParameterBlock(b.initial_play.data())) {
    problem.AddResidualBlock(new PriorCost(kZero, initial_sigma.data(), 6), nullptr, b.initial_play.data());
  }
  // Priors; entries with sigma 0 are held.
  std::vector<const double*> covariance_blocks;
  for (size_t r = 0; r < refs.size(); ++r) {
    const BlockRef& ref = refs[r];
    if (!problem.HasParameterBlock(ref.x)) continue;
    std::vector<int> held;
    for (int i = 0; i < ref.size; ++i)
      if (!(ref.sigma[i] > 0.0)) held.push_back(i);
    problem.AddResidualBlock(new PriorCost(prior_refs[r].x, ref.sigma, ref.size), nullptr, ref.x);
    if (static_cast<int>(held.size()) == ref.size || (ref.x == b.Sa.data() && !held.empty())) {
      problem.SetParameterBlockConstant(ref.x);
    } else if (ref.x == b.Sa.data()) {
      problem.SetManifold(ref.x, new SymmetricManifold);
      covariance_blocks.push_back(ref.x);
    } else {
      if (!held.empty()) problem.SetManifold(ref.x, new ceres::SubsetManifold(ref.size, held));
      covariance_blocks.push_back(ref.x);
    }
  }
  // Non-negative physical parameters.
  for (double* x : {b.mk.data(), b.tau.data(), b.backlash.data()})
    for (int i = 0; i < 6; ++i)
      if (!problem.IsParameterBlockConstant(x)) problem.SetParameterLowerBound(x, i, 0.0);
  for (int i = 0; i < 3; ++i) problem.SetParameterLowerBound(b.G.data(), i, 0.0);

  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  sopt.max_num_iterations = options.max_iterations;
  sopt.num_threads = options.threads;
  sopt.function_tolerance = options.function_tolerance;
  sopt.gradient_tolerance = 1e-14;
  sopt.parameter_tolerance = 1e-10;
  sopt.logging_type = options.progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  sopt.minimizer_progress_to_stdout = options.progress;
  // Nearly linear (small deviations): start with Gauss-Newton-sized steps.
  sopt.initial_trust_region_radius = 1e12;
  sopt.max_trust_region_radius = 1e16;
  // The elimination order: the control points in time, then every other block. The deviation
  // spline makes the information a block band (a residual reaches bandwidth + 1 consecutive
  // control points) with a dense border (the machine parameters), whose Cholesky factor in this
  // order fills the band and the border only. Ceres' own choice (AMD over the blocks) factored
  // more slowly (seed 4001, one run each at load ~6, so noisy: the second pass's linear solver
  // 25.8 s against 16.6 s; the estimates equal to 5e-12 relative, the sigmas to 3e-10). One
  // group per control point fixes their order (CAMD keeps the groups' order).
  {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    int group = 0;
    std::unordered_set<const double*> in_chain;
    for (auto& c : P.control)
      if (problem.HasParameterBlock(c.data())) {
        ordering->AddElementToGroup(c.data(), group++);
        in_chain.insert(c.data());
      }
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    for (double* x : all)
      if (in_chain.count(x) == 0) ordering->AddElementToGroup(x, group);
    sopt.linear_solver_ordering = ordering;
  }
  std::vector<double*> chain;
  for (auto& c : P.control)
    if (problem.HasParameterBlock(c.data())) chain.push_back(c.data());
  // The banded solver with Ceres' settings above: the same trust region, tolerances and
  // iteration limit. Its rank check is the covariance's (which follows when asked for).
  detail::BandedSolverOptions bopt;
  bopt.bandwidth = P.bandwidth;
  bopt.threads = options.threads;
  bopt.max_iterations = sopt.max_num_iterations;
  bopt.function_tolerance = sopt.function_tolerance;
  bopt.gradient_tolerance = sopt.gradient_tolerance;
  bopt.parameter_tolerance = sopt.parameter_tolerance;
  bopt.initial_trust_region_radius = sopt.initial_trust_region_radius;
  bopt.max_trust_region_radius = sopt.max_trust_region_radius;
  bopt.min_trust_region_radius = sopt.min_trust_region_radius;
  bopt.min_lm_diagonal = sopt.min_lm_diagonal;
  bopt.max_lm_diagonal = sopt.max_lm_diagonal;
  bopt.min_relative_decrease = sopt.min_relative_decrease;
  bopt.max_consecutive_invalid_steps = sopt.max_num_consecutive_invalid_steps;
  bopt.progress = options.progress;
  const bool banded = options.solver == IdentifySolver::Banded;

  Blocks start_blocks = P.blocks;
  const double setup_seconds = secondsSince(start);
  // The banded solver's last H, at the solution: the covariance's (one evaluation less).
  detail::NormalEquations information;
  bool failed = false, converged = true, rank_deficient = false;
  std::string pass_message;
  std::string report;
  for (int pass = 0; pass < options.backlash_passes; ++pass) {
    if (pass > 0) {
      Vec6 bl = Eigen::Map<const Vec6>(b.backlash.data());
      playSides(&P.samples, bl);
    }
    if (banded) {
      bopt.check_rank = !options.covariance && pass + 1 == options.backlash_passes;
      const bool last = pass + 1 == options.backlash_passes;
      const detail::BandedSolverSummary bs =
          detail::solveBanded(problem, chain, bopt, last && options.covariance ? &information : nullptr);
      result.iterations += bs.iterations;
      if (pass == 0) result.initial_cost = bs.initial_cost;
      result.final_cost = bs.final_cost;
      report += "pass " + std::to_string(pass + 1) + ": " + bs.report();
      if (bs.status == detail::BandedSolverStatus::Failed) {
        failed = true;
        result.message = "pass " + std::to_string(pass + 1) + ": " + bs.message;
        break;
      }
      rank_deficient = bs.status == detail::BandedSolverStatus::RankDeficient;
      converged = bs.status != detail::BandedSolverStatus::NoConvergence;
      pass_message = "pass " + std::to_string(pass + 1) + ": " + bs.message;
      continue;
    }
    ceres::Solver::Summary summary;
    ceres::Solve(sopt, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size()) - 1;
    if (pass == 0) result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    report = summary.FullReport();
    if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable()) {
      failed = true;
      result.message = summary.message;
      break;
    }
    converged = summary.termination_type == ceres::CONVERGENCE;
    pass_message = "pass " + std::to_string(pass + 1) + ": " + summary.message;
  }
  char timing[160];
  std::snprintf(timing, sizeof timing, "identification setup (samples, problem) %.3f s, solve %.3f s\n", setup_seconds,
                secondsSince(start) - setup_seconds);
  result.solver_report = report + timing;
  result.solve_seconds = secondsSince(start);
  if (failed) {
    result.status = IdentifyStatus::SolverFailed;
    return result;
  }
  // Rank deficient (checked without a covariance): converged, but the information is singular.
  result.status = rank_deficient ? IdentifyStatus::CovarianceFailed
                  : converged    ? IdentifyStatus::Converged
                                 : IdentifyStatus::NoConvergence;
  if (result.status != IdentifyStatus::Converged) result.message = pass_message;

  // Residual statistics (unweighted).
  {
    double enc2 = 0.0;
    Vec3 f2 = Vec3::Zero(), w2 = Vec3::Zero();
    size_t n_imu = 0;
    for (size_t i = 0; i < n; ++i) {
      double u;
      const size_t j = encoderSegment(P.spline, rec.t[i], &u);
      const detail::EncoderResidual e{&P.samples[i], P.spline.h, u, 1.0, options.load_angular_acceleration};
      double out[6];
      e(P.control[j].data(), P.control[j + 1].data(), P.control[j + 2].data(), P.control[j + 3].data(), b.mk.data(),
        b.G.data(), b.cg.data(), b.tau.data(), b.backlash.data(), b.initial_play.data(), out);
      for (double v : out) enc2 += v * v;
    }
    for (size_t i = 0; i < n; i += static_cast<size_t>(options.imu_decimation)) {
      double out[6];
      imuResidualAt(P.samples, rec, i, P.spline, P.control, b, prior.imu.time_offset, options, out);
      for (int k = 0; k < 3; ++k) {
        f2[k] += out[k] * out[k];
        w2[k] += out[3 + k] * out[3 + k];
      }
      ++n_imu;
    }
    result.encoder_rms = std::sqrt(enc2 / (6.0 * static_cast<double>(n)));
    result.accel_rms = (f2 / static_cast<double>(n_imu)).cwiseSqrt();
    result.gyro_rms = (w2 / static_cast<double>(n_imu)).cwiseSqrt();
  }

  // The 1-sigmas (ambient, through each block's manifold), then the model and the reports.
  fusion::MachineModel prior_copy3 = prior;
  const std::vector<BlockRef> out_refs = blockRefs(P.blocks, prior_copy3);
  std::vector<std::vector<double>> sig(out_refs.size()), sig_white(out_refs.size());
  bool have_cov = false;
  if (options.covariance && !covariance_blocks.empty()) {
    const auto cov_start = Clock::now();
    detail::BandedCovarianceOptions copt;
    copt.bandwidth = P.bandwidth;
    copt.threads = options.threads;
    std::vector<double*> wanted;
    for (const double* x : covariance_blocks) wanted.push_back(const_cast<double*>(x));
    detail::BandedCovariance cov;
    std::string why;
    const bool quantisation = options.quantisation_correlation != QuantisationCorrelation::White &&
                              options.encoder_resolution > 0.0 && !encoder_blocks.empty();
    const detail::CorrelatedRows correlated =
        quantisation ? quantisationRows(P.samples, encoder_blocks, options) : detail::CorrelatedRows{};
    if (detail::bandedCovariance(problem, chain, wanted, copt, &cov, &why, information.n > 0 ? &information : nullptr,
                                 quantisation ? &correlated : nullptr)) {
      have_cov = true;
      result.sigma_with_quantisation = quantisation;
      if (options.quantisation_correlation != QuantisationCorrelation::White)
        result.sigma_note = quantisationNote(options, quantisation);
      for (size_t r = 0; r < out_refs.size(); ++r) {
        const BlockRef& ref = out_refs[r];
        const auto it = std::find(covariance_blocks.begin(), covariance_blocks.end(), ref.x);
        if (it == covariance_blocks.end()) continue;
        const size_t w = static_cast<size_t>(it - covariance_blocks.begin());
        const Eigen::MatrixXd& c = cov.ambient[w];
        const Eigen::MatrixXd& c_white = cov.white_ambient[w];
        sig[r].assign(static_cast<size_t>(ref.size), 0.0);
        sig_white[r].assign(static_cast<size_t>(ref.size), 0.0);
        for (int i = 0; i < ref.size; ++i) {
          sig[r][static_cast<size_t>(i)] = std::sqrt(std::max(0.0, c(i, i)));
          sig_white[r][static_cast<size_t>(i)] = std::sqrt(std::max(0.0, c_white(i, i)));
        }
        if (lin == nullptr) continue;
        const int t = problem.ParameterBlockTangentSize(ref.x);
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(ref.size, t);
        Eigen::VectorXd d(t);
        Eigen::Map<const Eigen::VectorXd> fit(ref.x, ref.size);
        Eigen::Map<const Eigen::VectorXd> from(blockRefs(start_blocks, prior_copy3)[r].x, ref.size);
        if (const ceres::Manifold* m = problem.GetManifold(ref.x)) {
          m->PlusJacobian(from.data(), plus.data());
          m->Minus(fit.data(), from.data(), d.data());
        } else {
          plus.setIdentity();
          d = fit - from;
        }
        Eigen::VectorXd inv_var(ref.size);
        for (int i = 0; i < ref.size; ++i) inv_var[i] = ref.sigma[i] > 0.0 ? 1.0 / (ref.sigma[i] * ref.sigma[i]) : 0.0;
        lin->refs.push_back(r);
        lin->plus.emplace_back(plus);
        lin->delta.conservativeResize(lin->delta.size() + t);
        lin->delta.tail(t) = d;
        const long o = lin->prior_information.rows();
        lin->prior_information.conservativeResizeLike(Eigen::MatrixXd::Zero(o + t, o + t));
        lin->prior_information.bottomRightCorner(t, t) = plus.transpose() * inv_var.asDiagonal() * plus;
      }
      if (lin != nullptr) {
        // The chunks are combined by the white information (so the estimate is the same with
        // or without the quantisation's correlation); the correlation adds its excess
        // Lambda (Cov - Lambda^-1) Lambda, which identifyInChunks sums over the chunks.
        const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(cov.tangent.rows(), cov.tangent.cols());
        lin->information = cov.white_tangent.ldlt().solve(identity);
        lin->excess = lin->information * (cov.tangent - cov.white_tangent) * lin->information;
        lin->start = start_blocks;
      }
    } else {
      result.status = IdentifyStatus::CovarianceFailed;
      result.message = "the covariance could not be computed: " + why;
    }
    result.covariance_seconds = secondsSince(cov_start);
  }
  writeReport(P.blocks, sig, sig_white, have_cov, prior, options, &result);
  result.deviation = P.spline;
  for (size_t j = 0; j < P.control.size(); ++j)
    result.deviation.control[j] = Eigen::Map<const Vec6>(P.control[j].data());
  result.samples = rec.t.size();
  result.solve_seconds = secondsSince(start) - result.covariance_seconds;
  return result;
}

}  // namespace

IdentifyResult identifyMachine(const CommissioningRecord& rec, const fusion::MachineModel& prior,
                               const IdentifyOptions& options) {
  return identifyOne(rec, prior, options, nullptr);
}

IdentifyResult identifyInChunks(const ChunkSource& next, const fusion::MachineModel& prior,
                                const IdentifyOptions& options, double max_encoder_gap, int chunk_every) {
  HEXAPOSE_ENSURE(chunk_every >= 1, "identifyInChunks: chunk_every must be >= 1");
  IdentifyResult total;
  total.model = prior;
  total.status = IdentifyStatus::Converged;
  total.chunks = 0;
  Eigen::MatrixXd information, excess;
  Eigen::VectorXd rhs;
  Linearisation first;
  CommissioningRecord chunk;
  std::string why;
  double enc2 = 0.0;
  Vec3 f2 = Vec3::Zero(), w2 = Vec3::Zero();
  auto failed = [&](const std::string& m) {
    total.status = IdentifyStatus::SolverFailed;
    total.message = m;
    return total;
  };
  for (int index = 0; next(&chunk, &why); ++index) {
    const std::string where =
        "chunk " + std::to_string(index + 1) +
        (chunk.t.empty() ? std::string() : " (from t = " + std::to_string(chunk.t.front()) + " s)");
    if (!checkRecord(chunk, max_encoder_gap, &why)) return failed(where + ": " + why);
    if (index % chunk_every != 0) {  // decimated: read and checked, not solved
      ++total.chunks_skipped;
      total.samples_skipped += chunk.t.size();
      continue;
    }
    total.chunk_starts.push_back(chunk.t.front());
    Linearisation lin;
    const IdentifyResult r = identifyOne(chunk, prior, options, &lin);
    if (r.status != IdentifyStatus::Converged && r.status != IdentifyStatus::NoConvergence)
      return failed(where + ": " + toString(r.status) + ": " + r.message);
    if (lin.refs.empty()) return failed(where + ": no covariance (the chunks are combined by their information)");
    if (total.chunks == 0) {
      first = lin;
      information = Eigen::MatrixXd::Zero(lin.information.rows(), lin.information.cols());
      excess = Eigen::MatrixXd::Zero(lin.information.rows(), lin.information.cols());
      rhs = Eigen::VectorXd::Zero(lin.delta.size());
      total.sigma_with_quantisation = r.sigma_with_quantisation;
      total.sigma_note = r.sigma_note;
    } else if (lin.refs != first.refs || lin.delta.size() != rhs.size()) {
      return failed(where + ": its free parameters differ from the first chunk's");
    }
    // Each chunk's posterior holds the prior once: its data's share is the rest.
    information += lin.information - lin.prior_information;
    rhs += lin.information * lin.delta;
    excess += lin.excess;  // the chunks' encoder errors are independent of each other's
    if (r.status == IdentifyStatus::NoConvergence) total.status = IdentifyStatus::NoConvergence;
    ++total.chunks;
    total.samples += r.samples;
    total.iterations += r.iterations;
    total.initial_cost += r.initial_cost;
    total.final_cost += r.final_cost;
    total.solve_seconds += r.solve_seconds;
    total.covariance_seconds += r.covariance_seconds;
    const double ns = static_cast<double>(r.samples);
    enc2 += r.encoder_rms * r.encoder_rms * ns;
    f2 += r.accel_rms.cwiseAbs2() * ns;
    w2 += r.gyro_rms.cwiseAbs2() * ns;
  }
  if (!why.empty()) return failed(why);
  if (total.chunks == 0) return failed("the record holds no chunk");
  // sum_i (Lambda_i - Lambda_0) + Lambda_0, and sum_i Lambda_i delta_i - (m - 1) Lambda_0 delta_0 with
  // delta_0 = 0 (the prior is the start of every chunk).
  information += first.prior_information;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(information);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()[0] > 1e-14 * eig.eigenvalues().maxCoeff())) {
    return failed("the combined information of the chunks is not positive definite");
  }
  const Eigen::MatrixXd cov =
      eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::VectorXd delta = cov * rhs;
  // The combined estimate's sandwich: Lambda^-1 + Lambda^-1 (sum of the chunks' excess) Lambda^-1.
  const Eigen::MatrixXd sandwich = cov + cov * excess * cov;
  Blocks values = first.start;
  fusion::MachineModel scratch = prior;
  const std::vector<BlockRef> refs = blockRefs(values, scratch);
  std::vector<std::vector<double>> sig(refs.size()), sig_white(refs.size());
  long offset = 0;
  for (size_t q = 0; q < first.refs.size(); ++q) {
    const BlockRef& ref = refs[first.refs[q]];
    const Eigen::MatrixXd& plus = first.plus[q];
    const long t = plus.cols();
    Eigen::Map<Eigen::VectorXd>(ref.x, ref.size) += plus * delta.segment(offset, t);
    const Eigen::MatrixXd c = plus * sandwich.block(offset, offset, t, t) * plus.transpose();
    const Eigen::MatrixXd c_white = plus * cov.block(offset, offset, t, t) * plus.transpose();
    sig[first.refs[q]].resize(static_cast<size_t>(ref.size));
    sig_white[first.refs[q]].resize(static_cast<size_t>(ref.size));
    for (int i = 0; i < ref.size; ++i) {
      sig[first.refs[q]][static_cast<size_t>(i)] = std::sqrt(std::max(0.0, c(i, i)));
      sig_white[first.refs[q]][static_cast<size_t>(i)] = std::sqrt(std::max(0.0, c_white(i, i)));
    }
    offset += t;
  }
  writeReport(values, sig, sig_white, true, prior, options, &total);
  const double n = static_cast<double>(total.samples);
  total.encoder_rms = std::sqrt(enc2 / n);
  total.accel_rms = (f2 / n).cwiseSqrt();
  total.gyro_rms = (w2 / n).cwiseSqrt();
  return total;
}

}  // namespace hexapose::commission

namespace hexapose::commission {

fusion::ImuCalibration toIdentifiedGauge(const fusion::ImuCalibration& c) {
  fusion::ImuCalibration out = c;
  const Mat3 C_a = c.accel_scale_misalignment - hat(c.mount_rotation);
  const Mat3 antisym = 0.5 * (C_a - C_a.transpose());  // = -[theta']x
  out.mount_rotation = -Vec3(antisym(2, 1), antisym(0, 2), antisym(1, 0));
  out.accel_scale_misalignment = 0.5 * (C_a + C_a.transpose());
  out.gyro_scale_misalignment = c.gyro_scale_misalignment - hat(c.mount_rotation) + hat(out.mount_rotation);
  return out;
}

}  // namespace hexapose::commission
