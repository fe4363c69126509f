// hexapose allan: overlapping Allan deviation per axis of an IMU or accelerometer record and
// the fit of white-noise density N, bias instability B and random walk K (imu/allan.hpp).
// Streams the CSV (one running sum per sample and axis is all it keeps).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "hexapose/imu/allan.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct AllanOptions {
  std::string imu;
  std::string out;
  int points_per_decade = 10;
};

int runAllan(const AllanOptions& o) {
  if (o.points_per_decade < 1 || o.points_per_decade > 100) {
    throw io::InputError("--points-per-decade: expected 1..100, got " + std::to_string(o.points_per_decade));
  }
  std::vector<std::string> axes;
  {
    const io::CsvReader probe(o.imu, {"t"});
    if (probe.hasColumn("ax")) {
      axes = {"ax", "ay", "az", "wx", "wy", "wz"};
    } else if (probe.hasColumn("a")) {
      axes = {"a"};
    } else if (probe.hasColumn("volts")) {
      axes = {"volts"};
    } else {
      throw io::InputError(o.imu + ": expected six-axis columns t,ax,ay,az,wx,wy,wz or one-axis t,a (or t,volts)");
    }
  }
  std::vector<std::string> columns = {"t"};
  columns.insert(columns.end(), axes.begin(), axes.end());
  io::CsvReader reader(o.imu, columns);
  std::vector<imu::AllanAccumulator> acc(axes.size());
  std::vector<double> row(columns.size());
  double t_first = 0.0, t_prev = 0.0;
  size_t n = 0;
  while (reader.next(row)) {
    if (n == 0) {
      t_first = row[0];
    } else if (!(row[0] > t_prev)) {
      io::throwAt(o.imu, reader.line(), "time t must be strictly increasing");
    }
    t_prev = row[0];
    for (size_t a = 0; a < axes.size(); ++a) acc[a].push(row[a + 1]);
    ++n;
  }
  if (n < 100)
    throw io::InputError(o.imu + ": need at least 100 samples for an Allan deviation, got " + std::to_string(n));
  const double dt = (t_prev - t_first) / static_cast<double>(n - 1);

  std::vector<std::vector<imu::AllanPoint>> curves;
  for (const auto& a : acc) curves.push_back(a.compute(dt, o.points_per_decade));
  std::printf("hexapose allan: %s, %zu samples at %.6g Hz (%.1f s)\n", o.imu.c_str(), n, 1.0 / dt, t_prev - t_first);
  std::printf("%-6s %14s %14s %14s %9s  %s\n", "axis", "N [u/rtHz]", "B [u]", "K [u/rts]", "rms_res",
              "u = m/s^2 (a*), rad/s (w*), V");
  std::vector<std::string> comments = {"hexapose allan of " + o.imu + ": overlapping Allan deviation [u] per axis",
                                       "fit sigma^2 = N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3"};
  for (size_t a = 0; a < axes.size(); ++a) {
    const imu::AllanFit fit = imu::fitAllan(curves[a]);
    char line[256];
    std::snprintf(line, sizeof line, "%-6s %14.6g %14.6g %14.6g %9.3g  %s", axes[a].c_str(), fit.white_density,
                  fit.bias_instability, fit.random_walk, fit.rms_relative_residual, imu::toString(fit.status));
    std::printf("%s\n", line);
    std::snprintf(line, sizeof line, "fit %s: N %.6g, B %.6g, K %.6g (%s)", axes[a].c_str(), fit.white_density,
                  fit.bias_instability, fit.random_walk, imu::toString(fit.status));
    comments.emplace_back(line);
  }
  if (!o.out.empty()) {
    std::vector<std::string> out_columns = {"tau"};
    out_columns.insert(out_columns.end(), axes.begin(), axes.end());
    out_columns.push_back("clusters");
    io::CsvWriter w(o.out, out_columns, comments);
    for (size_t i = 0; i < curves[0].size(); ++i) {
      w << curves[0][i].tau;
      for (const auto& c : curves) w << c[i].deviation;
      w << static_cast<double>(n) / static_cast<double>(curves[0][i].cluster_size);
      w.endRow();
    }
    w.close();
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<AllanOptions>();
  sub.add_option("--imu", o->imu, "IMU CSV t,ax,ay,az,wx,wy,wz (or one-axis t,a / t,volts), fixed rate")->required();
  sub.add_option("--out", o->out, "Allan deviation CSV: tau, one column per axis, clusters");
  sub.add_option("--points-per-decade", o->points_per_decade, "averaging times per decade")->capture_default_str();
  return [o] { return runAllan(*o); };
}

const bool registered = registerSubcommand(
    {"allan", "Overlapping Allan deviation per axis and the fitted noise density, bias instability, random walk",
     setup});

}  // namespace
}  // namespace hexapose::apps
