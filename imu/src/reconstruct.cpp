#include "hexapose/imu/reconstruct.hpp"

#include <algorithm>
#include <cstring>

namespace hexapose::imu {

SeriesCheck windowIndices(std::span<const double> t, double t0, double t1, std::size_t* begin,
                          std::size_t* end) noexcept {
  if (t.size() < 3) return {SeriesStatus::TooShort, t.size()};
  if (!std::isfinite(t0) || !std::isfinite(t1)) return {SeriesStatus::NonFinite, 0};
  const double half_step = 0.5 * (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (t0 < t.front() - half_step || t1 > t.back() + half_step || !(t1 > t0)) return {SeriesStatus::OutsideRecord, 0};
  const auto b = std::lower_bound(t.begin(), t.end(), t0);
  auto e = std::upper_bound(t.begin(), t.end(), t1);
  if (b == t.end() || e == t.begin()) return {SeriesStatus::OutsideRecord, 0};
  --e;
  *begin = static_cast<std::size_t>(b - t.begin());
  *end = static_cast<std::size_t>(e - t.begin());
  if (*end < *begin + 2) return {SeriesStatus::TooShort, *begin};
  return {};
}

namespace {

ReconstructionSummary checkReconstruction(std::span<const double> t, std::span<const double> v,
                                          std::span<const double> x, std::size_t begin, std::size_t end,
                                          std::span<double> v_out, std::span<double> x_out) {
  ReconstructionSummary s;
  const std::size_t n = t.size();
  if (v.size() != n || x.size() != n || v_out.size() != n || x_out.size() != n) {
    s.status = SeriesStatus::SizeMismatch;
    return s;
  }
  if (end >= n || end < begin + 2) {
    s.status = SeriesStatus::TooShort;
    s.index = end;
    return s;
  }
  SeriesCheck c = validateSeries(t, v, 3);
  if (c.ok()) c = validateSeries(t, x, 3);
  s.status = c.status;
  s.index = c.index;
  return s;
}

// Applies v_c = v - p(tau), x_c = x - x(0) - P(tau) with P the integral of p, inside the
// window, and the rest values outside it.
void applyPolynomial(std::span<const double> t, std::span<const double> v, std::span<const double> x, std::size_t begin,
                     std::size_t end, const ReconstructionSummary& s, std::span<double> v_out,
                     std::span<double> x_out) {
  const std::size_t n = t.size();
  const double tb = t[begin];
  for (std::size_t k = begin; k <= end; ++k) {
    const double tau = t[k] - tb;
    const double p = s.p0 + tau * (s.p1 + tau * s.p2);
    const double P = tau * (s.p0 + tau * (0.5 * s.p1 + tau * s.p2 / 3.0));
    const double vk = v[k], xk = x[k];
    v_out[k] = vk - p;
    x_out[k] = xk - s.x_start - P;
  }
  for (std::size_t k = 0; k < begin; ++k) v_out[k] = x_out[k] = 0.0;
  const double x_end = x_out[end];
  for (std::size_t k = end + 1; k < n; ++k) {
    v_out[k] = 0.0;
    x_out[k] = x_end;
  }
}

}  // namespace

ReconstructionSummary reconstructLinear(std::span<const double> t, std::span<const double> v, std::span<const double> x,
                                        std::size_t begin, std::size_t end, std::span<double> v_out,
                                        std::span<double> x_out) noexcept {
  ReconstructionSummary s = checkReconstruction(t, v, x, begin, end, v_out, x_out);
  if (!s.ok()) return s;
  const double T = t[end] - t[begin];
  s.v_start = v[begin];
  s.v_end = v[end];
  s.x_start = x[begin];
  // Eq. (8): v_c = v + tau (v0 - vT)/T - v0, i.e. p = v0 + tau (vT - v0)/T; eq. (9) is its integral.
  s.p0 = s.v_start;
  s.p1 = (s.v_end - s.v_start) / T;
  s.p2 = 0.0;
  applyPolynomial(t, v, x, begin, end, s, v_out, x_out);
  return s;
}

ReconstructionSummary reconstructQuadratic(std::span<const double> t, std::span<const double> v,
                                           std::span<const double> x, std::size_t begin, std::size_t end,
                                           double end_displacement, std::span<double> v_out,
                                           std::span<double> x_out) noexcept {
  ReconstructionSummary s = checkReconstruction(t, v, x, begin, end, v_out, x_out);
  if (!s.ok()) return s;
  if (!std::isfinite(end_displacement)) {
    s.status = SeriesStatus::NonFinite;
    return s;
  }
  const double T = t[end] - t[begin];
  s.v_start = v[begin];
  s.v_end = v[end];
  s.x_start = x[begin];
  s.p0 = s.v_start;
  // p1 T + p2 T^2 = dv,  p1 T^2/2 + p2 T^3/3 = dx  =>  p2 = (dv T/2 - dx) 6 / T^3 ... solved below.
  const double dv = s.v_end - s.v_start;
  const double dx = x[end] - s.x_start - s.v_start * T - end_displacement;
  // From the two equations: p2 T^3 (1/2 - 1/3) = dv T^2/2 - dx  =>  p2 = 6 (dv T/2 - dx) / T^3.
  s.p2 = 6.0 * (0.5 * dv * T - dx) / (T * T * T);
  s.p1 = (dv - s.p2 * T * T) / T;
  applyPolynomial(t, v, x, begin, end, s, v_out, x_out);
  return s;
}

SeriesCheck resampleLinear(std::span<const double> t_src, std::span<const double> y_src, std::span<const double> t,
                           std::span<double> out) noexcept {
  if (out.size() != t.size()) return {SeriesStatus::SizeMismatch, 0};
  const SeriesCheck c = validateSeries(t_src, y_src, 1);
  if (!c.ok()) return c;
  std::size_t j = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double tk = t[k];
    if (!(tk >= t_src.front() && tk <= t_src.back())) {
      out[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    while (j + 1 < t_src.size() && t_src[j + 1] < tk) ++j;
    if (j + 1 >= t_src.size() || t_src[j] == tk) {
      out[k] = t_src[j] == tk ? y_src[j] : y_src.back();
      continue;
    }
    const double w = (tk - t_src[j]) / (t_src[j + 1] - t_src[j]);
    out[k] = y_src[j] + w * (y_src[j + 1] - y_src[j]);
  }
  return {};
}

bool ReduceOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  std::string inner;
  if (filter) {
    FirDesignOptions f = fir;
    f.sample_rate_hz = std::max(f.sample_rate_hz, 2.0 * (f.cutoff_hz + f.transition_hz));
    if (!f.isValid(&inner)) return fail("fir: " + inner);
  }
  if (remove_bias_model && !(bias_model.time_constant > 0.0 && std::isfinite(bias_model.c0) &&
                             std::isfinite(bias_model.c1) && std::isfinite(bias_model.t0)))
    return fail("bias model: need finite c0, c1, t0 and time_constant > 0");
  if (window_given && !(window_t1 > window_t0)) return fail("window: need t0 < t1");
  if (!(sensor_delay_s >= 0.0) || !std::isfinite(sensor_delay_s)) return fail("sensor_delay_s must be >= 0");
  if (!rest.isValid(&inner)) return fail("rest detection: " + inner);
  if (method == ReconstructionMethod::Smoother && !smoother.isValid(&inner)) return fail("smoother: " + inner);
  return true;
}

namespace {
std::string at(std::span<const double> t, std::size_t index) {
  if (index < t.size()) return " at sample " + std::to_string(index) + " (t = " + std::to_string(t[index]) + " s)";
  return "";
}
}  // namespace

ReduceResult reduceMotion(const ReduceInput& input, const ReduceOptions& options) {
  ReduceResult r;
  auto fail = [&](SeriesStatus status, std::size_t index, const std::string& what) {
    r.status = status;
    r.index = index;
    r.message = what + ": " + toString(status) + at(input.t, index);
    return r;
  };
  std::string why;
  if (!options.isValid(&why)) {
    r.status = SeriesStatus::InvalidOptions;
    r.message = "options: " + why;
    return r;
  }
  const std::size_t n = input.t.size();
  const SeriesCheck check = validateSeries(input.t, input.a, std::max<std::size_t>(3, minimumSamples(options.rule)));
  if (!check.ok()) return fail(check.status, check.index, "acceleration record");
  if (!input.encoder.empty() && input.encoder.size() != n) return fail(SeriesStatus::SizeMismatch, 0, "encoder");
  const std::span<const double> t = input.t;
  r.a.assign(input.a.begin(), input.a.end());

  // 1. Low-pass FIR, zero phase.
  if (options.filter) {
    FirDesignOptions fo = options.fir;
    fo.sample_rate_hz = static_cast<double>(n - 1) / (t.back() - t.front());
    FirFilter filter;
    const FirDesignSummary ds = designLowPassFir(fo, &filter);
    if (!ds.ok()) {
      r.status = ds.status;
      r.message = "fir design: " + ds.message;
      return r;
    }
    r.fir_taps = filter.taps.size();
    std::vector<double> filtered(n);
    const SeriesCheck fc = applyZeroPhase(filter, r.a, filtered);
    if (!fc.ok()) return fail(fc.status, fc.index, "fir");
    r.a.swap(filtered);
  }
  // 2. Bias removal with the fitted drift model (2).
  if (options.remove_bias_model) {
    for (std::size_t k = 0; k < n; ++k) r.a[k] -= options.bias_model.evaluate(t[k]);
  }
  // 3. Move window.
  std::size_t begin = 0, end = n - 1;
  const bool needs_window = options.method != ReconstructionMethod::None;
  RestDetectSummary rest;
  bool have_rest = false;
  if (options.window_given) {
    const SeriesCheck wc = windowIndices(t, options.window_t0, options.window_t1, &begin, &end);
    if (!wc.ok()) {
      r.status = wc.status;
      r.index = n;  // no sample to blame
      r.message = "window [" + std::to_string(options.window_t0) + ", " + std::to_string(options.window_t1) + "] s " +
                  (wc.status == SeriesStatus::OutsideRecord ? "is not inside the record [" + std::to_string(t.front()) +
                                                                  ", " + std::to_string(t.back()) + "] s"
                                                            : "holds fewer than 3 samples");
      return r;
    }
    have_rest = true;
  } else if (needs_window) {
    rest = detectMoveWindow(t, r.a, options.rest);
    const bool encoder_only_ok = options.method == ReconstructionMethod::Smoother && !input.encoder.empty();
    if (rest.status == SeriesStatus::Ok) {
      have_rest = true;
      if (options.detect_window || options.method == ReconstructionMethod::Smoother) {
        begin = rest.window.begin;
        end = rest.window.end;
      }
    } else if (rest.status == SeriesStatus::NoMove) {
      // At rest throughout: the whole record is the (empty) move.
    } else if (!encoder_only_ok) {
      return fail(rest.status, rest.index, "rest detection (reconstruction needs rest before and after the move)");
    }
  }
  r.window_begin = begin;
  r.window_end = end;

  r.v.assign(n, 0.0);
  r.x.assign(n, 0.0);
  if (options.method == ReconstructionMethod::Smoother) {
    if (options.sensor_delay_s > 0.0) {
      std::vector<double> shifted(n);
      std::vector<double> t_ahead(n);
      for (std::size_t k = 0; k < n; ++k) t_ahead[k] = std::min(t[k] + options.sensor_delay_s, t.back());
      const SeriesCheck sc = resampleLinear(t, r.a, t_ahead, shifted);
      if (!sc.ok()) return fail(sc.status, sc.index, "sensor delay compensation");
      r.a.swap(shifted);
    }
    std::vector<unsigned char> mask;
    if (have_rest) {
      mask.assign(n, 0);
      for (std::size_t k = 0; k < n; ++k) mask[k] = (k < begin || k > end) ? 1 : 0;
    }
    std::vector<double> a_s(n);
    r.smoother = smoothMotion({t, r.a, mask, input.encoder}, options.smoother, {r.x, r.v, a_s, {}});
    if (!r.smoother.ok()) return fail(r.smoother.status, r.smoother.index, "smoother");
    r.a.swap(a_s);
    r.status = SeriesStatus::Ok;
    return r;
  }
  // 4. Cumulative integration, v(t0) = 0, x(t0) = 0.
  SeriesCheck ic = integrateCumulative(options.rule, t, r.a, 0.0, r.v);
  if (!ic.ok()) return fail(ic.status, ic.index, "integrating a");
  ic = integrateCumulative(options.rule, t, r.v, 0.0, r.x);
  if (!ic.ok()) return fail(ic.status, ic.index, "integrating v");
  // 5. Reconstruction.
  if (options.method == ReconstructionMethod::Linear) {
    r.reconstruction = reconstructLinear(t, r.v, r.x, begin, end, r.v, r.x);
    if (!r.reconstruction.ok()) return fail(r.reconstruction.status, r.reconstruction.index, "reconstruction");
  } else if (options.method == ReconstructionMethod::Quadratic) {
    double D = options.end_displacement;
    if (!std::isfinite(D)) {
      if (input.encoder.empty() || !std::isfinite(input.encoder[begin]) || !std::isfinite(input.encoder[end])) {
        r.status = SeriesStatus::NonFinite;
        r.message = "quadratic reconstruction needs the end displacement: give an encoder record covering the window";
        return r;
      }
      D = input.encoder[end] - input.encoder[begin];
    }
    r.end_displacement = D;
    r.reconstruction = reconstructQuadratic(t, r.v, r.x, begin, end, D, r.v, r.x);
    if (!r.reconstruction.ok()) return fail(r.reconstruction.status, r.reconstruction.index, "reconstruction");
  }
  r.status = SeriesStatus::Ok;
  return r;
}

}  // namespace hexapose::imu
