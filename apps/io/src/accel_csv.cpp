#include "hexapose/io/accel_csv.hpp"

#include "hexapose/imu/sensor_tuning.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"

namespace hexapose::io {

AccelRecord readAccelCsv(const std::string& path, const imu::SensorModel* sensor, size_t min_samples) {
  AccelRecord r;
  bool has_a = false, has_volts = false;
  {
    CsvReader probe(path, {"t"});
    has_a = probe.hasColumn("a");
    has_volts = probe.hasColumn("volts");
  }
  if (!has_a && !has_volts) throwAt(path, 0, "expected columns 't, a' (s, m/s^2) or 't, volts' (s, V)");
  if (has_a) {
    CsvColumns c = readCsvColumns(
        path, has_volts ? std::vector<std::string>{"t", "a", "volts"} : std::vector<std::string>{"t", "a"});
    requireStrictlyIncreasingTime(c, 0, path);
    r.t = std::move(c.columns[0]);
    r.a = std::move(c.columns[1]);
    if (has_volts) r.volts = std::move(c.columns[2]);
    r.lines = std::move(c.lines);
  } else {
    if (sensor == nullptr || !sensor->voltage.enabled) {
      throwAt(path, 0, "has 't, volts' but no 'a' column: give --sensor with a voltage output to convert volts");
    }
    CsvColumns c = readCsvColumns(path, {"t", "volts"});
    requireStrictlyIncreasingTime(c, 0, path);
    r.t = std::move(c.columns[0]);
    r.volts = std::move(c.columns[1]);
    r.lines = std::move(c.lines);
    r.a.resize(r.volts.size());
    for (size_t k = 0; k < r.volts.size(); ++k) r.a[k] = imu::voltsToSi(sensor->voltage, r.volts[k]);
    r.from_volts = true;
  }
  if (r.t.size() < min_samples) {
    throwAt(path, r.lines.empty() ? 0 : r.lines.back(),
            "too short: " + std::to_string(r.t.size()) + " samples, need at least " + std::to_string(min_samples));
  }
  return r;
}

void readPositionCsv(const std::string& path, std::vector<double>* t, std::vector<double>* x) {
  CsvColumns c = readCsvColumns(path, {"t", "x"});
  requireStrictlyIncreasingTime(c, 0, path);
  *t = std::move(c.columns[0]);
  *x = std::move(c.columns[1]);
}

void writeMotionCsv(const std::string& path, const std::vector<double>& t, const std::vector<double>& a,
                    const std::vector<double>& v, const std::vector<double>& x,
                    const std::vector<std::string>& comments) {
  CsvWriter w(path, {"t", "a", "v", "x"}, comments);
  for (size_t k = 0; k < t.size(); ++k) {
    w << t[k] << a[k] << v[k] << x[k];
    w.endRow();
  }
  w.close();
}

}  // namespace hexapose::io
