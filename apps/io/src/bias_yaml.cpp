#include "hexapose/io/bias_yaml.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "hexapose/io/errors.hpp"
#include "hexapose/io/yaml.hpp"

namespace hexapose::io {

void writeBiasYaml(const std::string& path, const BiasFile& file) {
  std::ostringstream y;
  y << std::setprecision(17);
  y << "# hexapose bias-fit: zero-input drift model, equation (2) of the paper\n";
  y << "model: exponential-drift   # y(t) = c0 + c1 exp(-(t - t0_s) / time_constant_s)\n";
  y << "unit: " << toString(file.unit) << "\n";
  y << "c0: " << file.model.c0 << "\n";
  y << "c1: " << file.model.c1 << "\n";
  y << "time_constant_s: " << file.model.time_constant << "\n";
  y << "t0_s: " << file.model.t0 << "\n";
  if (file.fit) {
    const auto& f = *file.fit;
    y << "status: " << imu::toString(f.status) << "\n";
    if (std::isfinite(f.sigma_c0)) {
      y << "sigma: {c0: " << f.sigma_c0 << ", c1: " << f.sigma_c1 << ", time_constant_s: " << f.sigma_time_constant
        << "}\n";
    }
    y << "residuals: {count: " << f.residuals.count << ", mean: " << f.residuals.mean << ", rms: " << f.residuals.rms
      << ", autocorr_lag1: " << f.residuals.autocorr_lag1 << ", autocorr_lag2: " << f.residuals.autocorr_lag2 << "}\n";
  }
  if (!file.source.empty()) y << "source: \"" << file.source << "\"\n";
  writeYamlText(path, y.str(), "bias file");
}

BiasFile loadBiasYaml(const std::string& path) {
  const YamlView root = YamlView::loadFile(path);
  root.allowKeys({"model", "unit", "c0", "c1", "time_constant_s", "t0_s", "sigma", "residuals", "status", "source"});
  const std::string model = root["model"].asString();
  if (model != "exponential-drift") root["model"].fail("expected 'exponential-drift', got '" + model + "'");
  BiasFile f;
  f.unit = root["unit"].asEnum<BiasUnit>();
  if (root.has("status")) root["status"].asEnum<imu::BiasFitStatus>();  // a status bias-fit writes
  f.model.c0 = root["c0"].asDouble();
  f.model.c1 = root["c1"].asDouble();
  f.model.time_constant = root["time_constant_s"].asDouble();
  if (!(f.model.time_constant > 0.0)) root["time_constant_s"].fail("must be > 0 [s]");
  f.model.t0 = root["t0_s"].asDouble();
  if (auto s = root.optional("sigma")) s->allowKeys({"c0", "c1", "time_constant_s"});
  if (auto r = root.optional("residuals")) r->allowKeys({"count", "mean", "rms", "autocorr_lag1", "autocorr_lag2"});
  f.source = root.getString("source", "");
  return f;
}

}  // namespace hexapose::io
