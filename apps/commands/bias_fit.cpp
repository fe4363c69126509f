// hexapose bias-fit: fit the zero-input drift model y(t) = C0 + C1 exp(-t/T) (eq. (2)) to a
// static record and check its residual (eq. (3)); writes bias.yaml for `hexapose reduce`.
#include <cmath>
#include <cstdio>
#include <memory>

#include "hexapose/imu/bias_model.hpp"
#include "hexapose/io/bias_yaml.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct BiasFitCliOptions {
  std::string zero_input;
  std::string out = "bias.yaml";
};

int runBiasFit(const BiasFitCliOptions& o) {
  bool has_a = false;
  {
    io::CsvReader probe(o.zero_input, {"t"});
    has_a = probe.hasColumn("a");
    if (!has_a && !probe.hasColumn("volts"))
      io::throwAt(o.zero_input, 0, "expected columns 't, a' (s, m/s^2) or 't, volts' (s, V)");
  }
  const std::string column = has_a ? "a" : "volts";
  io::CsvColumns c = io::readCsvColumns(o.zero_input, {"t", column});
  io::requireStrictlyIncreasingTime(c, 0, o.zero_input);
  if (c.rows() < 8) {
    io::throwAt(o.zero_input, c.lines.back(),
                "too short: " + std::to_string(c.rows()) + " samples, the drift fit needs at least 8");
  }
  const imu::BiasFitSummary s = imu::fitBiasModel(c.columns[0], c.columns[1]);
  const char* unit = has_a ? "m/s^2" : "V";
  if (!s.usable()) {
    std::fprintf(stderr, "hexapose bias-fit: %s: fit failed (%s): %s\n", o.zero_input.c_str(), imu::toString(s.status),
                 s.message.c_str());
    return 1;
  }
  const double n = static_cast<double>(s.residuals.count);
  const double bound = 2.0 / std::sqrt(n);  // 95 % band of a white residual's autocorrelation
  std::printf("zero-input drift model y(t) = C0 + C1 exp(-(t - t0)/T), %zu samples of '%s' [%s], t0 = %g s\n", c.rows(),
              column.c_str(), unit, s.model.t0);
  std::printf("  C0 = %.8g +- %.3g %s\n", s.model.c0, s.sigma_c0, unit);
  std::printf("  C1 = %.8g +- %.3g %s\n", s.model.c1, s.sigma_c1, unit);
  std::printf("  T  = %.8g +- %.3g s\n", s.model.time_constant, s.sigma_time_constant);
  std::printf("  start values (automatic): C0 = %.6g, C1 = %.6g, T = %.6g s; %d LM iterations; %s\n",
              s.initial_model.c0, s.initial_model.c1, s.initial_model.time_constant, s.iterations,
              imu::toString(s.status));
  std::printf("residual e(t) = a_out(t) - y(t), eq. (3):\n");
  std::printf("  mean = %.3g %s, rms = %.3g %s, std = %.3g %s\n", s.residuals.mean, unit, s.residuals.rms, unit,
              s.residuals.std_dev, unit);
  std::printf("  autocorrelation lag 1 = %.4f, lag 2 = %.4f (white-noise 95 %% band +-%.4f): %s\n",
              s.residuals.autocorr_lag1, s.residuals.autocorr_lag2, bound,
              std::abs(s.residuals.autocorr_lag2) <= bound ? "negligible beyond lag 1, as eq. (3) assumes"
                                                           : "NOT negligible beyond lag 1");
  if (s.correlation_inflation > 1.2) {
    std::printf(
        "  the residual is correlated: for an AR(1) residual the sigmas above are %.2fx too small "
        "(C0 +- %.3g, C1 +- %.3g, T +- %.3g s)\n",
        s.correlation_inflation, s.correlation_inflation * s.sigma_c0, s.correlation_inflation * s.sigma_c1,
        s.correlation_inflation * s.sigma_time_constant);
  }
  if (s.status == imu::BiasFitStatus::Degenerate) {
    std::fprintf(stderr,
                 "hexapose bias-fit: warning: the record does not determine C0, C1 and T separately "
                 "(uncertainties unavailable); the curve itself is usable\n");
  }
  io::BiasFile file;
  file.model = s.model;
  file.unit = has_a ? io::BiasUnit::MetresPerSecond2 : io::BiasUnit::Volts;
  file.fit = s;
  file.source = o.zero_input;
  io::writeBiasYaml(o.out, file);
  if (o.out != "-") std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<BiasFitCliOptions>();
  sub.add_option("--zero-input", o->zero_input, "zero-input (static) record CSV: t,a (s, m/s^2) or t,volts (s, V)")
      ->required();
  sub.add_option("--out", o->out, "bias model YAML for `reduce --bias-model`; '-' is stdout")->capture_default_str();
  return [o] { return runBiasFit(*o); };
}

const bool registered = registerSubcommand(
    {"bias-fit", "Fit the zero-input bias drift y(t) = C0 + C1 exp(-t/T) (paper eq. 2) by Levenberg-Marquardt", setup});

}  // namespace
}  // namespace hexapose::apps
