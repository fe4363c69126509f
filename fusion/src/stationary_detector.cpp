#include "hexapose/fusion/stationary_detector.hpp"

#include <cmath>
#include <limits>

#include "hexapose/core/ensure.hpp"

namespace hexapose::fusion {

namespace {
constexpr int kMinPartialWindow = 2;  ///< samples before a partial window is tested
}  // namespace

double chiSquareQuantile(double dof, double z) noexcept {
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}

StationaryDetector::StationaryDetector(int window, double z_enter, double z_exit) : window_(window), z_exit_(z_exit) {
  HEXAPOSE_ENSURE(window >= 2 && window <= kMaxWindow, "StationaryDetector: window must be in [2, 512] samples");
  HEXAPOSE_ENSURE(std::isfinite(z_enter) && std::isfinite(z_exit) && z_enter <= z_exit,
                  "StationaryDetector: z_enter <= z_exit, both finite");
  enter_ = chiSquareQuantile(6.0 * (window - 1), z_enter);
  exit_ = chiSquareQuantile(6.0 * (window - 1), z_exit);
  reset();
}

void StationaryDetector::reset(bool still) noexcept {
  next_ = 0;
  count_ = 0;
  still_ = still;
  statistic_ = std::numeric_limits<double>::quiet_NaN();
}

bool StationaryDetector::push(const Vec3& f_over_sigma, const Vec3& w_over_sigma) noexcept {
  if (!f_over_sigma.allFinite() || !w_over_sigma.allFinite()) {
    reset();
    return false;
  }
  ring_[next_] << f_over_sigma, w_over_sigma;
  next_ = (next_ + 1) % window_;
  if (count_ < window_) ++count_;
  const bool full = count_ == window_;
  // a partial window only tests a stillness already assumed (after a reset at rest)
  if (!full && !(still_ && count_ >= kMinPartialWindow)) return still_;
  // two passes over the window (exact, no running sums that drift over hours); a partial
  // window fills ring_[0, count_)
  Vec6 mean = Vec6::Zero();
  for (int k = 0; k < count_; ++k) mean += ring_[k];
  mean /= static_cast<double>(count_);
  double t = 0.0;
  for (int k = 0; k < count_; ++k) t += (ring_[k] - mean).squaredNorm();
  statistic_ = t;
  const double exit = full ? exit_ : chiSquareQuantile(6.0 * (count_ - 1), z_exit_);
  still_ = still_ ? t <= exit : t <= enter_;
  return still_;
}

}  // namespace hexapose::fusion
