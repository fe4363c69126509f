#pragma once
/// bias.yaml: the zero-input drift model of eq. (2) that `hexapose bias-fit` writes and
/// `hexapose reduce --bias-model` reads. Strict keys (a typo is an error naming file and key):
///
///   model: exponential-drift          # y(t) = c0 + c1 exp(-(t - t0_s) / time_constant_s)
///   unit: m/s^2                       # or V (a `t, volts` zero-input record)
///   c0: -1.1682                       # [unit]
///   c1: 0.0959                        # [unit]
///   time_constant_s: 25418.3          # [s]
///   t0_s: 0.0                         # time origin [s] on the sensor's power-on clock
///   sigma: {c0: ..., c1: ..., time_constant_s: ...}        # optional, 1-sigma
///   residuals: {count: ..., mean: ..., rms: ..., autocorr_lag1: ..., autocorr_lag2: ...}  # optional
///   status: converged                 # optional
///   source: zero.csv                  # optional, free text
#include <optional>
#include <string>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/imu/bias_model.hpp"

namespace hexapose::io {

enum class BiasUnit { MetresPerSecond2, Volts };
/// Named by their unit symbols (the key `unit:` of the file).
inline constexpr EnumName<BiasUnit> kBiasUnitNames[] = {
    {BiasUnit::MetresPerSecond2, "m/s^2"},
    {BiasUnit::Volts, "V"},
};
HEXAPOSE_ENUM_TABLE(BiasUnit, kBiasUnitNames, Volts);

struct BiasFile {
  imu::BiasModel model;
  BiasUnit unit = BiasUnit::MetresPerSecond2;
  std::optional<imu::BiasFitSummary> fit;  ///< set when written from a fit (sigmas, residuals)
  std::string source;
};

/// Writes `file` (with the fit's sigmas and residual statistics when present).
void writeBiasYaml(const std::string& path, const BiasFile& file);
/// Reads and checks a bias file (time_constant_s > 0, finite numbers); throws InputError.
BiasFile loadBiasYaml(const std::string& path);

}  // namespace hexapose::io
