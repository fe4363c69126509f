#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <system_error>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"

namespace hexapose::apps {

std::filesystem::path shippedDir(ShippedData what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path bin = exe.parent_path();
  // Build tree: the marker names the source tree.
  std::ifstream marker(bin / "hexapose-source-dir.txt");
  std::string source;
  if (marker && std::getline(marker, source) && !source.empty()) {
    const fs::path dir =
        what == ShippedData::Config ? fs::path(source) / "config" : fs::path(source) / "apps" / "plots";
    if (fs::is_directory(dir, ec)) return dir;
  }
  const fs::path dir = bin.parent_path() / "share" / "hexapose" / (what == ShippedData::Config ? "config" : "plots");
  if (fs::is_directory(dir, ec)) return dir;
  return {};
}

std::string configPath(const std::string& relative) {
  const std::filesystem::path local = std::filesystem::path("config") / relative;
  if (std::filesystem::exists(local)) return local.string();
  const std::filesystem::path shipped = shippedDir(ShippedData::Config);
  // Not found anywhere: the local path, so that the reader's error names what was looked for.
  return shipped.empty() ? local.string() : (shipped / relative).string();
}

std::vector<std::string> poseColumns() { return {"t", "x", "y", "z", "qw", "qx", "qy", "qz"}; }
std::vector<std::string> lengthColumns() { return {"t", "l1", "l2", "l3", "l4", "l5", "l6"}; }

TimedPoses readPoseCsv(const std::string& path) {
  const io::CsvColumns table = io::readCsvColumns(path, poseColumns());
  io::requireStrictlyIncreasingTime(table, 0, path);
  TimedPoses out;
  for (size_t i = 0; i < table.rows(); ++i) {
    const auto c = [&](size_t k) { return table.columns[k][i]; };
    const Eigen::Quaterniond q(c(4), c(5), c(6), c(7));
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      io::throwAt(path, table.lines[i],
                  "quaternion (qw, qx, qy, qz) has norm " + std::to_string(q.norm()) +
                      ", expected a unit quaternion (within 1e-6)");
    }
    out.t.push_back(c(0));
    out.T_b_p.push_back(Pose::fromQuaternion(q, Vec3(c(1), c(2), c(3))));
    out.lines.push_back(table.lines[i]);
  }
  return out;
}

TimedLengths readLengthsCsv(const std::string& path) {
  const io::CsvColumns table = io::readCsvColumns(path, lengthColumns());
  io::requireStrictlyIncreasingTime(table, 0, path);
  TimedLengths out;
  for (size_t i = 0; i < table.rows(); ++i) {
    StrutLengths l;
    for (int k = 0; k < 6; ++k) {
      l[k] = table.columns[k + 1][i];
      if (!(l[k] > 0.0)) {
        io::throwAt(path, table.lines[i], "l" + std::to_string(k + 1) + " must be a positive length in m");
      }
    }
    out.t.push_back(table.columns[0][i]);
    out.lengths.push_back(l);
    out.lines.push_back(table.lines[i]);
  }
  return out;
}

TimedImu readImuCsv(const std::string& path) {
  const io::CsvColumns table = io::readCsvColumns(path, {"t", "ax", "ay", "az", "wx", "wy", "wz"});
  io::requireStrictlyIncreasingTime(table, 0, path);
  TimedImu out;
  for (size_t i = 0; i < table.rows(); ++i) {
    const auto c = [&](size_t k) { return table.columns[k][i]; };
    out.samples.push_back({c(0), Vec3(c(1), c(2), c(3)), Vec3(c(4), c(5), c(6))});
    out.lines.push_back(table.lines[i]);
  }
  return out;
}

void requireSameTimes(const std::vector<double>& t_a, const std::string& path_a, const std::vector<double>& t_b,
                      const std::vector<long>& lines_b, const std::string& path_b) {
  for (size_t i = 0; i < std::min(t_a.size(), t_b.size()); ++i) {
    if (std::abs(t_a[i] - t_b[i]) > 1e-9) {
      io::throwAt(path_b, lines_b[i],
                  "t = " + std::to_string(t_b[i]) + " but row " + std::to_string(i + 1) + " of " + path_a +
                      " has t = " + std::to_string(t_a[i]) + ": the files must be sampled at the same times");
    }
  }
  if (t_a.size() != t_b.size()) {
    io::throwAt(path_b, 0,
                std::to_string(t_b.size()) + " data rows, but " + path_a + " has " + std::to_string(t_a.size()) +
                    ": the files must be sampled at the same times");
  }
}

}  // namespace hexapose::apps
