#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <system_error>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/csv_stream.hpp"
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

std::filesystem::path makeOutputDir(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw io::InputError(path + ": cannot create the output folder: " + ec.message());
  return path;
}

std::string configPath(const std::string& relative) {
  const std::filesystem::path local = std::filesystem::path("config") / relative;
  std::error_code ignored;  // a path the file system refuses falls through to the reader's error
  if (std::filesystem::exists(local, ignored)) return local.string();
  const std::filesystem::path shipped = shippedDir(ShippedData::Config);
  // Not found anywhere: the local path, so that the reader's error names what was looked for.
  return shipped.empty() ? local.string() : (shipped / relative).string();
}

std::vector<std::string> poseColumns() { return {"t", "x", "y", "z", "qw", "qx", "qy", "qz"}; }
std::vector<std::string> lengthColumns() { return {"t", "l1", "l2", "l3", "l4", "l5", "l6"}; }

// The whole-file readers are the streaming ones (hexapose/io/csv_stream.hpp) run to the end,
// so both report the same errors on the same line.
TimedPoses readPoseCsv(const std::string& path) {
  io::PoseCsvStream in(path);
  TimedPoses out;
  double t;
  Pose T_b_p;
  while (in.next(&t, &T_b_p)) {
    out.t.push_back(t);
    out.T_b_p.push_back(T_b_p);
    out.lines.push_back(in.line());
  }
  return out;
}

TimedLengths readLengthsCsv(const std::string& path) {
  io::LengthsCsvStream in(path);
  TimedLengths out;
  double t;
  StrutLengths l;
  while (in.next(&t, &l)) {
    out.t.push_back(t);
    out.lengths.push_back(l);
    out.lines.push_back(in.line());
  }
  return out;
}

TimedImu readImuCsv(const std::string& path) {
  io::ImuCsvStream in(path);
  TimedImu out;
  imu::ImuSample s;
  while (in.next(&s)) {
    out.samples.push_back(s);
    out.lines.push_back(in.line());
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
