#include "hexapose/fusion/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "hexapose/core/ensure.hpp"
#include "hexapose/fusion/zero_phase.hpp"
#include "hexapose/imu/sensor_tuning.hpp"

namespace hexapose::fusion {

FkSummary CommandedPoses::next(const StrutLengths& lengths, Pose* T_b_p) {
  Pose T = seed_;
  const FkSummary s = forwardKinematics(geometry_, lengths, seed_, &T);
  if (s.converged()) seed_ = T;
  *T_b_p = seed_;
  return s;
}

namespace {
/// The stepper's options are a precondition (HEXAPOSE_ENSURE), checked before the corrector
/// (which would throw) is built from them.
const CorrectorOptions& ensuredValid(const CorrectorOptions& options) {
  HEXAPOSE_ENSURE_VALID(options);
  return options;
}
}  // namespace

PipelineStepper::PipelineStepper(const Geometry& geometry, const CorrectorOptions& options)
    : geometry_(geometry),
      options_(ensuredValid(options)),
      corrector_(geometry, options),
      imu_only_(options.ekf),
      T_i_p_(geometry.T_p_i.inverse()) {}

bool PipelineStepper::reset(const imu::ImuSample& imu, const StrutLengths& encoders, const Pose& T_b_p_commanded,
                            std::string* why) {
  status_counts_ = {};
  steps_ = fused_published_ = 0;
  if (corrector_.reset(imu, encoders, T_b_p_commanded) != CorrectorStatus::Ok) {
    if (why != nullptr) *why = "forward kinematics of the first encoder sample did not converge";
    return false;
  }
  // The two references: encoders alone (FK seeded by the previous FK) and IMU alone.
  forwardKinematics(geometry_, encoders, T_b_p_commanded, &T_b_p_encoder_, options_.fk);
  const Pose T_b_i0 = T_b_p_encoder_ * geometry_.T_p_i;
  imu::NavState x0;
  x0.t = imu.t;
  x0.R_b_i = T_b_i0.R;
  x0.p_b_i = T_b_i0.p;
  imu_only_.reset(x0, imu);
  return true;
}

void PipelineStepper::step(const imu::ImuSample& imu, const StrutLengths& encoders, const Pose& T_b_p_commanded,
                           PipelineSample* s) {
  s->status = corrector_.step(imu, encoders, T_b_p_commanded, &s->output);
  ++status_counts_[s->status];
  ++steps_;
  fused_published_ += s->output.fused_published ? 1 : 0;
  Pose next;
  const FkSummary fk = forwardKinematics(geometry_, encoders, T_b_p_encoder_, &next, options_.fk);
  if (fk.converged()) T_b_p_encoder_ = next;
  s->T_b_p_encoder_only = T_b_p_encoder_;
  s->encoder_only_iterations = fk.iterations;
  imu_only_.propagate(imu, corrector_.gravity());
  s->T_b_p_imu_only = Pose{imu_only_.state().R_b_i, imu_only_.state().p_b_i} * T_i_p_;
}

PipelineResult runPipeline(const Geometry& geometry, const CorrectorOptions& options, const ExperimentData& data) {
  PipelineResult result;
  const size_t n = data.imu.size();
  if (n < 2 || data.encoders.size() != n || data.T_b_p_commanded.size() != n) {
    result.message = "need at least 2 synchronous samples of imu, encoders and commanded poses";
    return result;
  }
  PipelineStepper stepper(geometry, options);
  if (!stepper.reset(data.imu[0], data.encoders[0], data.T_b_p_commanded[0], &result.message)) return result;
  result.samples.resize(n - 1);
  for (size_t k = 1; k < n; ++k) {
    stepper.step(data.imu[k], data.encoders[k], data.T_b_p_commanded[k], &result.samples[k - 1]);
  }
  result.status_counts = stepper.statusCounts();
  return result;
}

namespace {

double rmsNorm(const std::vector<double> (&c)[3]) {
  double sum = 0.0;
  for (size_t k = 0; k < c[0].size(); ++k) sum += c[0][k] * c[0][k] + c[1][k] * c[1][k] + c[2][k] * c[2][k];
  return std::sqrt(sum / static_cast<double>(std::max<size_t>(1, c[0].size())));
}

double hp20Rms(const std::vector<double> (&c)[3], double rate_hz) {
  if (!(rate_hz > 40.0) || c[0].size() < 2) return NAN;
  std::vector<double> hp[3];
  for (int a = 0; a < 3; ++a) hp[a] = zeroPhaseHighPass(c[a], rate_hz, 20.0);
  return rmsNorm(hp);
}

}  // namespace

ErrorRow errorRow(const Geometry& geometry, const std::string& id, const std::string& label,
                  std::span<const Pose> T_b_p_estimate, std::span<const Pose> T_b_p_truth, double rate_hz) {
  std::vector<double> ep[3], er[3];
  ErrorRow row;
  row.id = id;
  row.estimate = label;
  const size_t n = std::min(T_b_p_estimate.size(), T_b_p_truth.size());
  for (int a = 0; a < 3; ++a) {
    ep[a].reserve(n);
    er[a].reserve(n);
  }
  for (size_t k = 0; k < n; ++k) {
    const Pose& estimate = T_b_p_estimate[k];
    const Pose& truth = T_b_p_truth[k];
    const Vec3 dp = estimate.act(geometry.p_p_tcp) - truth.act(geometry.p_p_tcp);
    const Vec3 dr = logSO3(truth.R.transpose() * estimate.R);
    for (int a = 0; a < 3; ++a) {
      ep[a].push_back(dp[a]);
      er[a].push_back(dr[a]);
    }
    const double np = dp.norm(), nr = dr.norm();
    row.position_max = std::max(row.position_max, std::isfinite(np) ? np : INFINITY);
    row.rotation_max = std::max(row.rotation_max, std::isfinite(nr) ? nr : INFINITY);
  }
  row.position_rms = rmsNorm(ep);
  row.rotation_rms = rmsNorm(er);
  row.position_hp20_rms = hp20Rms(ep, rate_hz);
  row.rotation_hp20_rms = hp20Rms(er, rate_hz);
  return row;
}

std::vector<ErrorRow> errorTable(const Geometry& geometry, const PipelineResult& result,
                                 std::span<const Pose> T_b_p_truth, std::span<const Pose> T_b_p_commanded,
                                 double rate_hz) {
  const size_t n = result.samples.size();
  std::vector<Pose> commanded, encoder, imu_only, fused;
  commanded.reserve(n);
  encoder.reserve(n);
  imu_only.reserve(n);
  fused.reserve(n);
  double encoder_iterations = 0.0, fused_iterations = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const PipelineSample& s = result.samples[k];
    commanded.push_back(T_b_p_commanded[k + 1]);
    encoder.push_back(s.T_b_p_encoder_only);
    imu_only.push_back(s.T_b_p_imu_only);
    fused.push_back(s.output.T_b_p_fused);
    encoder_iterations += s.encoder_only_iterations;
    fused_iterations += s.output.fk.iterations;
  }
  const std::span<const Pose> truth = T_b_p_truth.subspan(1, n);
  const double nd = static_cast<double>(std::max<size_t>(1, n));
  std::vector<ErrorRow> table;
  table.push_back(errorRow(geometry, "commanded", "commanded (no measurement)", commanded, truth, rate_hz));
  table.push_back(errorRow(geometry, "encoder_fk", "encoder FK alone (seed: previous FK)", encoder, truth, rate_hz));
  table.back().mean_fk_iterations = encoder_iterations / nd;
  table.push_back(errorRow(geometry, "imu_strapdown", "IMU strapdown alone", imu_only, truth, rate_hz));
  table.push_back(errorRow(geometry, "fused", "hexapose fused (per-strut EKF)", fused, truth, rate_hz));
  table.back().mean_fk_iterations = fused_iterations / nd;
  return table;
}

namespace {

// One 2nd-order section of the 4th-order Butterworth high-pass of zero_phase.cpp (the same
// design, so the streamed hp20 equals zeroPhaseHighPass's), direct form II transposed.
struct HighPassSection {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  HighPassSection(double rate_hz, double cutoff_hz, double q) {
    const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
    const double norm = 1.0 / (1.0 + k / q + k * k);
    b0 = norm;
    b1 = -2.0 * norm;
    b2 = norm;
    a1 = 2.0 * (k * k - 1.0) * norm;
    a2 = (1.0 - k / q + k * k) * norm;
  }
  // Started at the steady state of a constant first input x0 (a high-pass maps it to 0).
  void start(double x0, double* s1, double* s2) const {
    *s1 = -b0 * x0;
    *s2 = -(b0 + b1) * x0;
  }
  double run(double x, double* s1, double* s2) const {
    const double out = b0 * x + *s1;
    *s1 = b1 * x - a1 * out + *s2;
    *s2 = b2 * x - a2 * out;
    return out;
  }
};

constexpr double kHp20Cutoff = 20.0;
constexpr size_t kSpillBlock = 4096;  // samples per spill read or write

std::array<HighPassSection, 2> hp20Sections(double rate_hz) {
  return {HighPassSection(rate_hz, kHp20Cutoff, 1.0 / (2.0 * std::cos(std::numbers::pi / 8.0))),
          HighPassSection(rate_hz, kHp20Cutoff, 1.0 / (2.0 * std::cos(3.0 * std::numbers::pi / 8.0)))};
}

}  // namespace

ErrorTableAccumulator::ErrorTableAccumulator(const Geometry& geometry, double rate_hz)
    : geometry_(geometry), rate_hz_(rate_hz) {
  if (rate_hz_ > 40.0) {
    pad_ = static_cast<size_t>(std::ceil(3.0 * rate_hz_ / kHp20Cutoff));
    head_.reserve(pad_ + 1);
    tail_.resize(pad_ + 1);
    spill_buffer_.reserve(kSpillBlock);
  }
}

ErrorTableAccumulator::~ErrorTableAccumulator() {
  if (spill_ != nullptr) std::fclose(spill_);
}

void ErrorTableAccumulator::forward(const Channels& x) {
  const std::array<HighPassSection, 2> sections = hp20Sections(rate_hz_);
  Channels y;
  for (size_t c = 0; c < kChannels; ++c) {
    double v = x[c];
    for (size_t k = 0; k < 2; ++k) {
      Section& st = state_[c][k];
      if (!started_) sections[k].start(v, &st.s1, &st.s2);
      v = sections[k].run(v, &st.s1, &st.s2);
    }
    y[c] = v;
  }
  started_ = true;
  spill_buffer_.push_back(y);
  if (spill_buffer_.size() < kSpillBlock) return;
  if (spill_ == nullptr && !spill_failed_) {
    spill_ = std::tmpfile();
    spill_failed_ = spill_ == nullptr;
  }
  if (spill_ != nullptr &&
      std::fwrite(spill_buffer_.data(), sizeof(Channels), spill_buffer_.size(), spill_) != spill_buffer_.size()) {
    spill_failed_ = true;
  }
  spilled_ += static_cast<int64_t>(spill_buffer_.size());
  spill_buffer_.clear();
}

void ErrorTableAccumulator::add(const Pose& T_b_p_commanded, const PipelineSample& s, const Pose& T_b_p_truth) {
  const Pose* estimates[4] = {&T_b_p_commanded, &s.T_b_p_encoder_only, &s.T_b_p_imu_only, &s.output.T_b_p_fused};
  Channels x;
  const Vec3 p_truth = T_b_p_truth.act(geometry_.p_p_tcp);
  for (int r = 0; r < 4; ++r) {
    const Vec3 dp = estimates[r]->act(geometry_.p_p_tcp) - p_truth;
    const Vec3 dr = logSO3(T_b_p_truth.R.transpose() * estimates[r]->R);
    sum_sq_[2 * r] += dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
    sum_sq_[2 * r + 1] += dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
    const double np = dp.norm(), nr = dr.norm();
    max_[2 * r] = std::max(max_[2 * r], std::isfinite(np) ? np : INFINITY);
    max_[2 * r + 1] = std::max(max_[2 * r + 1], std::isfinite(nr) ? nr : INFINITY);
    for (int a = 0; a < 3; ++a) {
      x[static_cast<size_t>(6 * r + a)] = dp[a];
      x[static_cast<size_t>(6 * r + 3 + a)] = dr[a];
    }
  }
  encoder_iterations_ += s.encoder_only_iterations;
  fused_iterations_ += s.output.fk.iterations;
  ++n_;
  if (pad_ == 0) return;
  tail_[tail_next_] = x;
  tail_next_ = (tail_next_ + 1) % tail_.size();
  if (head_.size() <= pad_) {
    head_.push_back(x);
    if (head_.size() == pad_ + 1) {
      // The head padding 2 x0 - x[i], i = pad..1, then x[0..pad].
      Channels p;
      for (size_t i = pad_; i >= 1; --i) {
        for (int c = 0; c < kChannels; ++c) p[c] = 2.0 * head_[0][c] - head_[i][c];
        forward(p);
      }
      for (const Channels& h : head_) forward(h);
    }
    return;
  }
  forward(x);
}

std::vector<ErrorRow> ErrorTableAccumulator::finish(std::string* why) {
  double hp_sum[8] = {};
  bool hp = pad_ > 0 && n_ >= 2;
  if (hp && head_.size() <= pad_) {
    // Shorter than the padding: the whole-record filter on the samples kept.
    for (size_t g = 0; g < 8; ++g) {
      std::vector<double> y[3];
      for (size_t a = 0; a < 3; ++a) {
        std::vector<double> x(head_.size());
        for (size_t k = 0; k < head_.size(); ++k) x[k] = head_[k][3 * g + a];
        y[a] = zeroPhaseHighPass(x, rate_hz_, kHp20Cutoff);
      }
      for (size_t k = 0; k < y[0].size(); ++k) hp_sum[g] += y[0][k] * y[0][k] + y[1][k] * y[1][k] + y[2][k] * y[2][k];
    }
  } else if (hp) {
    // The tail padding 2 x[n-1] - x[n-1-i], i = 1..pad, from the last pad + 1 samples.
    const size_t m = tail_.size();
    const Channels last = tail_[(tail_next_ + m - 1) % m];
    for (size_t i = 1; i <= pad_; ++i) {
      const Channels& xi = tail_[(tail_next_ + m - 1 - i) % m];
      Channels p;
      for (size_t c = 0; c < kChannels; ++c) p[c] = 2.0 * last[c] - xi[c];
      forward(p);
    }
    // The backward pass, from the last forward output to the first: the buffer still in
    // memory, then the spill file block by block from its end.
    const std::array<HighPassSection, 2> sections = hp20Sections(rate_hz_);
    std::array<std::array<Section, 2>, kChannels> back{};
    bool back_started = false;
    const int64_t first_kept = static_cast<int64_t>(pad_), end_kept = first_kept + n_;
    const auto backward = [&](const Channels& y, int64_t index) {
      Channels z;
      for (size_t c = 0; c < kChannels; ++c) {
        double v = y[c];
        for (size_t k = 0; k < 2; ++k) {
          if (!back_started) sections[k].start(v, &back[c][k].s1, &back[c][k].s2);
          v = sections[k].run(v, &back[c][k].s1, &back[c][k].s2);
        }
        z[c] = v;
      }
      back_started = true;
      if (index < first_kept || index >= end_kept) return;
      for (size_t g = 0; g < 8; ++g) {
        hp_sum[g] += z[3 * g] * z[3 * g] + z[3 * g + 1] * z[3 * g + 1] + z[3 * g + 2] * z[3 * g + 2];
      }
    };
    for (size_t k = spill_buffer_.size(); k-- > 0;) backward(spill_buffer_[k], spilled_ + static_cast<int64_t>(k));
    for (int64_t block_end = spilled_; block_end > 0 && !spill_failed_;) {
      const int64_t block_begin = std::max<int64_t>(0, block_end - static_cast<int64_t>(kSpillBlock));
      const size_t count = static_cast<size_t>(block_end - block_begin);
      spill_buffer_.resize(count);
      if (std::fseek(spill_, static_cast<long>(block_begin * static_cast<int64_t>(sizeof(Channels))), SEEK_SET) != 0 ||
          std::fread(spill_buffer_.data(), sizeof(Channels), count, spill_) != count) {
        spill_failed_ = true;
        break;
      }
      for (size_t k = count; k-- > 0;) backward(spill_buffer_[k], block_begin + static_cast<int64_t>(k));
      block_end = block_begin;
    }
    if (spill_failed_) {
      hp = false;
      if (why != nullptr) *why = "the hp20 spill file could not be written or read: hp20 columns are NaN";
    }
  }
  if (spill_ != nullptr) {
    std::fclose(spill_);
    spill_ = nullptr;
  }
  const double nd = static_cast<double>(std::max<int64_t>(1, n_));
  static const char* const kIds[4] = {"commanded", "encoder_fk", "imu_strapdown", "fused"};
  static const char* const kLabels[4] = {"commanded (no measurement)", "encoder FK alone (seed: previous FK)",
                                         "IMU strapdown alone", "hexapose fused (per-strut EKF)"};
  std::vector<ErrorRow> table(4);
  for (int r = 0; r < 4; ++r) {
    ErrorRow& row = table[static_cast<size_t>(r)];
    row.id = kIds[r];
    row.estimate = kLabels[r];
    row.position_rms = std::sqrt(sum_sq_[2 * r] / nd);
    row.rotation_rms = std::sqrt(sum_sq_[2 * r + 1] / nd);
    row.position_max = max_[2 * r];
    row.rotation_max = max_[2 * r + 1];
    row.position_hp20_rms = hp ? std::sqrt(hp_sum[2 * r] / nd) : NAN;
    row.rotation_hp20_rms = hp ? std::sqrt(hp_sum[2 * r + 1] / nd) : NAN;
  }
  table[1].mean_fk_iterations = encoder_iterations_ / nd;
  table[3].mean_fk_iterations = fused_iterations_ / nd;
  return table;
}

std::vector<std::string> estimateSummaryLines(const PipelineResult& result, const std::string& machine_source) {
  int64_t fused = 0;
  for (const PipelineSample& s : result.samples) fused += s.output.fused_published ? 1 : 0;
  return estimateSummaryLines(result.status_counts, fused, static_cast<int64_t>(result.samples.size()),
                              result.samples.empty() ? nullptr : &result.samples.back().output, machine_source);
}

std::vector<std::string> estimateSummaryLines(const CorrectorStatusCounts& status_counts, int64_t fused_published,
                                              int64_t samples, const CorrectorOutput* last,
                                              const std::string& machine_source) {
  std::vector<std::string> lines;
  char text[512];
  std::snprintf(text, sizeof text,
                "machine model: %s; integrity: fused pose published in %lld of %lld cycles; stationary (held at "
                "rest) in %lld",
                machine_source.c_str(), static_cast<long long>(fused_published), static_cast<long long>(samples),
                static_cast<long long>(last != nullptr ? last->stationary_cycles : 0));
  lines.emplace_back(text);
  std::string statuses = "statuses:";
  for (const CorrectorStatus s : enumValues<CorrectorStatus>()) {
    if (status_counts[s] > 0) statuses += std::string(" ") + toString(s) + " " + std::to_string(status_counts[s]);
  }
  lines.push_back(statuses);
  if (last != nullptr) {
    std::snprintf(text, sizeof text,
                  "final backlash offsets [um]: %.3f %.3f %.3f %.3f %.3f %.3f; compliance scales 1 + c_k: %.4f %.4f "
                  "%.4f %.4f %.4f %.4f",
                  last->backlash[0] * 1e6, last->backlash[1] * 1e6, last->backlash[2] * 1e6, last->backlash[3] * 1e6,
                  last->backlash[4] * 1e6, last->backlash[5] * 1e6, last->compliance_scale[0],
                  last->compliance_scale[1], last->compliance_scale[2], last->compliance_scale[3],
                  last->compliance_scale[4], last->compliance_scale[5]);
    lines.emplace_back(text);
  }
  return lines;
}

std::string errorTableText(const std::vector<ErrorRow>& table) {
  std::string text = "TCP error against the truth:\n\n";
  char line[256];
  std::snprintf(line, sizeof line, "| %-38s | %12s | %12s | %14s | %14s | %7s |\n", "estimate", "pos RMS [um]",
                "pos max [um]", "rot RMS [urad]", "rot max [urad]", "FK iter");
  text += line;
  text += "|" + std::string(40, '-') + "|" + std::string(14, '-') + "|" + std::string(14, '-') + "|" +
          std::string(16, '-') + "|" + std::string(16, '-') + "|" + std::string(9, '-') + "|\n";
  for (const ErrorRow& r : table) {
    char iterations[16] = "-";
    if (r.mean_fk_iterations >= 0) std::snprintf(iterations, sizeof iterations, "%.2f", r.mean_fk_iterations);
    std::snprintf(line, sizeof line, "| %-38s | %12.2f | %12.2f | %14.2f | %14.2f | %7s |\n", r.estimate.c_str(),
                  r.position_rms * 1e6, r.position_max * 1e6, r.rotation_rms * 1e6, r.rotation_max * 1e6, iterations);
    text += line;
  }
  return text;
}

std::string errorTableJson(const std::vector<ErrorRow>& table) {
  auto number = [](double v) {
    if (!std::isfinite(v)) return std::string("null");
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", v);
    return std::string(text);
  };
  std::string json = "[\n";
  for (size_t i = 0; i < table.size(); ++i) {
    const ErrorRow& r = table[i];
    json += "  {\"row\": \"" + r.id + "\", \"pos_rms_m\": " + number(r.position_rms) +
            ", \"pos_max_m\": " + number(r.position_max) + ", \"rot_rms_rad\": " + number(r.rotation_rms) +
            ", \"rot_max_rad\": " + number(r.rotation_max) + ", \"pos_hp20_rms_m\": " + number(r.position_hp20_rms) +
            ", \"rot_hp20_rms_rad\": " + number(r.rotation_hp20_rms) + "}";
    json += i + 1 < table.size() ? ",\n" : "\n";
  }
  return json + "]\n";
}

}  // namespace hexapose::fusion

namespace hexapose::fusion {
namespace {

struct TriadNoise {
  double white = 0.0, walk = 0.0, bias = 0.0;
};

TriadNoise triadNoise(const imu::SensorModel& m, double rate_hz) {
  TriadNoise n;
  for (int k = 0; k < m.axes; ++k) {
    const imu::AxisErrors& a = m.axis[static_cast<size_t>(k)];
    const double q_white = m.quantisation / std::sqrt(12.0 * rate_hz);
    n.white = std::max(n.white, std::hypot(a.white_density, q_white));
    n.walk = std::max(n.walk, imu::equivalentBiasRandomWalk(a));  // sqrt(K^2 + 2 B^2 / tau)
    n.bias = std::max(n.bias, std::abs(a.bias) + a.bias_instability);
  }
  return n;
}

}  // namespace

EkfOptions ekfOptionsFromImuModel(const imu::ImuModel& model, double rate_hz) {
  EkfOptions o;
  const TriadNoise a = triadNoise(model.accelerometer, rate_hz);
  const TriadNoise g = triadNoise(model.gyroscope, rate_hz);
  // floors keep the filter from trusting an ideal (all-off) sensor infinitely
  o.accel_noise_density = std::max(a.white, 1e-6);
  o.gyro_noise_density = std::max(g.white, 1e-8);
  o.accel_bias_random_walk = std::max(a.walk, 1e-7);
  o.gyro_bias_random_walk = std::max(g.walk, 1e-9);
  o.initial_accel_bias_sigma = std::max(2.0 * a.bias, 1e-4);
  o.initial_gyro_bias_sigma = std::max(2.0 * g.bias, 1e-6);
  return o;
}

double imuGroupDelay(const imu::ImuModel& model, double rate_hz) {
  return imu::bandLimitGroupDelay(model.accelerometer, rate_hz);
}

std::array<double, 3> imuBandLimitInverse(const imu::ImuModel& model, double rate_hz) {
  return imu::bandLimitInverseFir(model.accelerometer, rate_hz);
}

CorrectorOptions sensorCorrectorOptions(const imu::ImuModel& model, double rate_hz, bool band_limit_inverse) {
  CorrectorOptions options;
  options.ekf = ekfOptionsFromImuModel(model, rate_hz);
  options.imu_delay = imuGroupDelay(model, rate_hz);
  if (band_limit_inverse) options.imu_band_limit_inverse = imuBandLimitInverse(model, rate_hz);
  options.accel_range = model.accelerometer.range;
  options.gyro_range = model.gyroscope.range;
  return options;
}

}  // namespace hexapose::fusion
