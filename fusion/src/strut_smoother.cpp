#include "hexapose/fusion/strut_smoother.hpp"

#include <unistd.h>
#include <Eigen/Cholesky>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace hexapose::fusion {
using namespace strut_ekf;

namespace {

constexpr int kStateDoubles = 34;  // R (9, column-major), v, p, b_a, b_g, backlash (6), compliance (6), time offset

void packState(const StrutFilterState& x, double* d) {
  Eigen::Map<Mat3>{d} = x.nav.R_b_i;
  Eigen::Map<Vec3>{d + 9} = x.nav.v_b_i;
  Eigen::Map<Vec3>{d + 12} = x.nav.p_b_i;
  Eigen::Map<Vec3>{d + 15} = x.bias.b_a;
  Eigen::Map<Vec3>{d + 18} = x.bias.b_g;
  Eigen::Map<StrutLengths>{d + 21} = x.backlash;
  Eigen::Map<StrutLengths>{d + 27} = x.compliance;
  d[33] = x.time_offset;
}

StrutFilterState unpackState(const double* d, double t) {
  StrutFilterState x;
  x.nav.t = t;
  x.nav.R_b_i = Eigen::Map<const Mat3>(d);
  x.nav.v_b_i = Eigen::Map<const Vec3>(d + 9);
  x.nav.p_b_i = Eigen::Map<const Vec3>(d + 12);
  x.bias.b_a = Eigen::Map<const Vec3>(d + 15);
  x.bias.b_g = Eigen::Map<const Vec3>(d + 18);
  x.backlash = Eigen::Map<const StrutLengths>(d + 21);
  x.compliance = Eigen::Map<const StrutLengths>(d + 27);
  x.time_offset = d[33];
  return x;
}

/// y (-) x: the error state that retract(x, .) maps to y.
VecS minus(const StrutFilterState& y, const StrutFilterState& x) {
  VecS d;
  d.segment<3>(kTheta) = logSO3(x.nav.R_b_i.transpose() * y.nav.R_b_i);
  d.segment<3>(kVel) = y.nav.v_b_i - x.nav.v_b_i;
  d.segment<3>(kPos) = y.nav.p_b_i - x.nav.p_b_i;
  d.segment<3>(kAccelBias) = y.bias.b_a - x.bias.b_a;
  d.segment<3>(kGyroBias) = y.bias.b_g - x.bias.b_g;
  d.segment<6>(kBacklash) = y.backlash - x.backlash;
  d.segment<6>(kCompliance) = y.compliance - x.compliance;
  d[kTimeOffset] = y.time_offset - x.time_offset;
  return d;
}

/// RTS gain G = P_post Phi^T P_prior^-1, solved on the correlation matrix of P_prior (its
/// diagonal spans 1e-14 to 1); states of zero prior variance (not estimated) get a zero column.
bool rtsGain(const MatS& P_post, const MatS& Phi, const MatS& P_prior, MatS* G) {
  VecS d_inv;
  for (int i = 0; i < kStates; ++i) {
    const double v = P_prior(i, i);
    d_inv[i] = v > 0.0 && std::isfinite(v) ? 1.0 / std::sqrt(v) : 0.0;
  }
  MatS Pn = d_inv.asDiagonal() * P_prior * d_inv.asDiagonal();
  for (int i = 0; i < kStates; ++i) {
    if (d_inv[i] == 0.0) Pn(i, i) = 1.0;
  }
  const Eigen::LDLT<MatS> ldlt(Pn);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-12).all()) return false;
  const MatS Ct = Phi * P_post;  // (P_post Phi^T)^T
  const MatS Gt = d_inv.asDiagonal() * ldlt.solve(d_inv.asDiagonal() * Ct);
  *G = Gt.transpose();
  return G->allFinite();
}

/// A strut whose reading entered the update at `next` while the play operator shifted its
/// backlash offset since `prev` (a re-seed, the take-up of the play, cuts the row instead).
bool keptInWhileShifted(const SmootherStep& prev, const SmootherStep& next) {
  for (int k = 0; k < 6; ++k) {
    const bool shifted =
        next.x_prior.backlash[k] != prev.x_post.backlash[k] && !next.Phi.row(kBacklash + k).isZero(0.0);
    if (shifted && next.strut_in[k]) return true;
  }
  return false;
}

bool flagged(const CorrectorOutput& out, CorrectorStatus s) {
  return (out.status_flags & (1u << static_cast<unsigned>(s))) != 0;
}

}  // namespace

SmootherStep smootherStep(const PoseCorrector& corrector, const CorrectorOutput& out) {
  const StrutEkf& ekf = corrector.ekf();
  SmootherStep s;
  s.t = out.t;
  s.x_post = ekf.x();
  s.P_post = ekf.covariance();
  s.x_prior = ekf.priorState();
  s.P_prior = ekf.priorCovariance();
  s.Phi.setIdentity();
  s.Phi.topLeftCorner<15, 15>() = ekf.lastTransition();
  for (int k = 0; k < 6; ++k) {  // a backlash offset re-seeded at a reversal: its prior row is cut
    const int i = kBacklash + k;
    const double diag = s.P_prior(i, i);
    if (s.P_prior.row(i).cwiseAbs().sum() == std::abs(diag)) s.Phi.row(i).setZero();
  }
  s.p_p_i = corrector.machine().imu.lever_arm;
  s.filter_reseeds = out.filter_reseeds;
  const bool no_propagation = flagged(out, CorrectorStatus::BadTimeStep) || flagged(out, CorrectorStatus::NonFinite);
  const bool stale_prior = s.x_prior.nav.t != s.x_post.nav.t;  // keep_filter_prior off
  s.chain_break = no_propagation || stale_prior || flagged(out, CorrectorStatus::TimeGap);
  s.pass_through = no_propagation || stale_prior || !out.fused_published;
  s.T_b_p_published = out.T_b_p_fused;
  for (int k = 0; k < 6; ++k) s.strut_in[k] = std::isfinite(out.nis[k]);
  return s;
}

bool SmootherOptions::isValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(max_window_s >= 0.0) || !std::isfinite(max_window_s))
    return fail("max_window_s must be >= 0 (0: whole record)");
  if (max_window_s > 0.0 && !(min_window_s >= 0.0 && min_window_s <= max_window_s)) {
    return fail("min_window_s must be in [0, max_window_s]");
  }
  if (!(overlap_s >= 0.0) || !std::isfinite(overlap_s)) return fail("overlap_s must be >= 0");
  if (!(rest_speed > 0.0) || !(rest_duration_s >= 0.0)) return fail("rest_speed must be > 0, rest_duration_s >= 0");
  return true;
}

/// One forward-pass record: plain doubles, written raw to the spill file.
struct WindowedRtsSmoother::Record {
  double t;
  double flags;  // bit 0: has_next (G and x_prior_next valid), bit 1: pass-through
  double x_post[kStateDoubles];
  double x_prior_next[kStateDoubles];
  double G[kStates * kStates];  // column-major
  double pose[12];              // published pose (R column-major, p) for pass-through records
};

/// The records of the current window: the oldest in the spill file, the newest in memory.
class WindowedRtsSmoother::Store {
 public:
  Store(std::size_t memory_records, std::string directory)
      : memory_records_(memory_records), directory_(std::move(directory)) {}
  ~Store() {
    if (file_ != nullptr) std::fclose(file_);
  }
  std::size_t size() const { return in_file_ + memory_.size(); }
  std::size_t inMemory() const { return memory_.size(); }
  long spilled() const { return spilled_; }

  void append(const Record& r) {
    if (memory_.size() >= memory_records_) flush();
    if (memory_records_ == 0) {
      write(&r, 1);
      return;
    }
    memory_.push_back(r);
  }
  void get(std::size_t i, Record* r) {
    if (i >= in_file_) {
      *r = memory_[i - in_file_];
      return;
    }
    if (std::fseek(file_, static_cast<long>(i * sizeof(Record)), SEEK_SET) != 0 ||
        std::fread(r, sizeof(Record), 1, file_) != 1) {
      fail("read");
    }
  }
  /// Keeps records [from, size()) as the start of the next window.
  void keepTail(std::size_t from) {
    std::vector<Record> tail(size() - from);
    for (std::size_t i = from; i < size(); ++i) get(i, &tail[i - from]);
    in_file_ = 0;
    memory_.clear();
    for (const Record& r : tail) append(r);
  }

 private:
  void open() {
    if (directory_.empty()) {
      file_ = std::tmpfile();
      if (file_ == nullptr) fail("create (std::tmpfile)");
      return;
    }
    std::string path = directory_ + "/hexapose-smoother-XXXXXX";
    const int fd = mkstemp(path.data());
    if (fd < 0) fail(("create " + path).c_str());
    file_ = fdopen(fd, "w+b");
    unlink(path.c_str());  // removed when closed
    if (file_ == nullptr) fail("open");
  }
  void flush() {
    if (memory_.empty()) return;
    write(memory_.data(), memory_.size());
    memory_.clear();
  }
  void write(const Record* r, std::size_t n) {
    if (file_ == nullptr) open();
    if (std::fseek(file_, static_cast<long>(in_file_ * sizeof(Record)), SEEK_SET) != 0) fail("seek");
    if (std::fwrite(r, sizeof(Record), n, file_) != n) fail("write");
    in_file_ += n;
    spilled_ += static_cast<long>(n);
  }
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(std::string("smoother spill file") +
                             (directory_.empty() ? std::string(" (std::tmpfile)") : " in " + directory_) + ": " + what +
                             " failed: " + std::strerror(errno));
  }

  std::size_t memory_records_;
  std::string directory_;
  std::FILE* file_ = nullptr;
  std::size_t in_file_ = 0;
  long spilled_ = 0;
  std::vector<Record> memory_;
};

WindowedRtsSmoother::WindowedRtsSmoother(const Geometry& geometry, const SmootherOptions& options)
    : geometry_(geometry), options_(options) {
  std::string why;
  if (!options.isValid(&why)) throw std::invalid_argument("smoother options: " + why);
  store_ = std::make_unique<Store>(options.memory_records, options.spill_directory);
  summary_.record_bytes = sizeof(Record);
  close_t_ = NAN;
}

WindowedRtsSmoother::~WindowedRtsSmoother() = default;

void WindowedRtsSmoother::setSink(std::function<void(double, const Pose&)> sink) { sink_ = std::move(sink); }

void WindowedRtsSmoother::push(const SmootherStep& step) {
  ++summary_.cycles;
  if (pending_) {
    const SmootherStep& prev = *pending_;
    bool linked =
        !step.chain_break && step.filter_reseeds == prev.filter_reseeds && !prev.pass_through && !step.pass_through;
    if (linked && keptInWhileShifted(prev, step)) {
      linked = false;
      ++summary_.play_breaks;
    }
    MatS G = MatS::Zero();
    if (linked && !rtsGain(prev.P_post, step.Phi, step.P_prior, &G)) {
      linked = false;
      ++summary_.singular_gains;
    }
    if (!linked) ++summary_.chain_breaks;
    append(prev, linked, G, step.x_prior);
    *pending_ = step;
  } else {
    pending_ = std::make_unique<SmootherStep>(step);
  }
}

void WindowedRtsSmoother::append(const SmootherStep& step, bool has_next, const MatS& G,
                                 const StrutFilterState& x_prior_next) {
  Record r;
  r.t = step.t;
  r.flags = (has_next ? 1.0 : 0.0) + (step.pass_through ? 2.0 : 0.0);
  packState(step.x_post, r.x_post);
  packState(x_prior_next, r.x_prior_next);
  Eigen::Map<MatS>{r.G} = G;
  Eigen::Map<Mat3>{r.pose} = step.T_b_p_published.R;
  Eigen::Map<Vec3>{r.pose + 9} = step.T_b_p_published.p;
  if (!step.p_p_i.isZero(0.0)) geometry_.T_p_i.p = step.p_p_i;
  if (store_->size() == 0) window_start_t_ = step.t;
  store_->append(r);
  summary_.peak_records_in_memory = std::max(summary_.peak_records_in_memory, store_->inMemory());
  if (options_.max_window_s <= 0.0) return;  // whole record: smoothed in finish()

  const std::size_t index = store_->size() - 1;
  const bool slow = step.x_post.nav.v_b_i.norm() < options_.rest_speed;
  if (slow && !resting_) rest_since_ = step.t;
  resting_ = slow;
  if (std::isnan(close_t_)) {
    const double length = step.t - window_start_t_;
    const bool rest = resting_ && step.t - rest_since_ >= options_.rest_duration_s;
    if (length >= options_.max_window_s || (rest && length >= options_.min_window_s)) {
      close_t_ = step.t;
      close_index_ = index;
      at_rest_close_ = rest && length < options_.max_window_s;
    }
  }
  // A segment's end needs no future: the window closes there at once.
  if (!has_next && step.t - window_start_t_ >= options_.min_window_s) {
    at_rest_close_ = false;
    smoothWindow(index + 1, false);
    return;
  }
  if (!std::isnan(close_t_) && step.t - close_t_ >= options_.overlap_s) smoothWindow(close_index_ + 1, false);
}

void WindowedRtsSmoother::smoothWindow(std::size_t emit_count, bool final) {
  const std::size_t n = store_->size();
  if (n == 0) return;
  out_.resize(emit_count);
  Record r;
  StrutFilterState xs_next;
  const Pose T_i_p = geometry_.T_p_i.inverse();
  for (std::size_t j = n; j-- > 0;) {
    store_->get(j, &r);
    const unsigned flags = static_cast<unsigned>(r.flags);
    StrutFilterState xs = unpackState(r.x_post, r.t);
    const bool smoothed = (flags & 1u) != 0 && j + 1 < n;
    if (smoothed) {
      const VecS delta = minus(xs_next, unpackState(r.x_prior_next, r.t));
      xs = retract(xs, Eigen::Map<const MatS>(r.G) * delta);
    }
    xs_next = xs;
    if (j >= emit_count) continue;
    if ((flags & 2u) != 0) {
      out_[j] = {r.t, Pose{Eigen::Map<const Mat3>(r.pose), Eigen::Map<const Vec3>(r.pose + 9)}};
      ++summary_.pass_through;
    } else {
      out_[j] = {r.t, Pose{xs.nav.R_b_i, xs.nav.p_b_i} * T_i_p};
      if (smoothed) ++summary_.smoothed;
    }
  }
  ++summary_.windows;
  if (at_rest_close_) ++summary_.windows_at_rest;
  summary_.spilled_records = store_->spilled();
  if (final) {
    store_->keepTail(n);
  } else {
    store_->keepTail(emit_count);
  }
  close_t_ = NAN;
  at_rest_close_ = false;
  if (sink_) {
    for (const auto& [t, T] : out_) sink_(t, T);
  }
  if (store_->size() > 0) {
    Record first;
    store_->get(0, &first);
    window_start_t_ = first.t;
  }
}

void WindowedRtsSmoother::finish() {
  if (pending_) {
    append(*pending_, false, MatS::Zero(), pending_->x_prior);
    pending_.reset();
  }
  smoothWindow(store_->size(), true);
  resting_ = false;
}

}  // namespace hexapose::fusion
