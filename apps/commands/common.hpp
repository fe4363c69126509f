#pragma once
/// Small pieces the subcommands share: reading the conventions' pose and length files.
#include <filesystem>
#include <string>
#include <vector>

#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::apps {

struct TimedPoses {
  std::vector<double> t;
  std::vector<Pose> T_b_p;
  std::vector<long> lines;  ///< source line of each row
};

struct TimedLengths {
  std::vector<double> t;
  std::vector<StrutLengths> lengths;
  std::vector<long> lines;
};

/// Pose trajectory CSV `t, x, y, z, qw, qx, qy, qz` (s, m, unit q_b_p); t strictly
/// increasing, quaternion norm within 1e-6 of 1 (else an error naming the line).
TimedPoses readPoseCsv(const std::string& path);
/// Strut lengths CSV `t, l1..l6` (s, m); t strictly increasing, lengths > 0.
TimedLengths readLengthsCsv(const std::string& path);

struct TimedImu {
  std::vector<imu::ImuSample> samples;
  std::vector<long> lines;
};

/// Six-axis IMU CSV `t, ax, ay, az, wx, wy, wz` (s, m/s^2, rad/s); t strictly increasing.
TimedImu readImuCsv(const std::string& path);

/// Throws InputError naming `path_b` and the line when the two files' times differ
/// (|t_a - t_b| > 1e-9 s) or their row counts differ.
void requireSameTimes(const std::vector<double>& t_a, const std::string& path_a, const std::vector<double>& t_b,
                      const std::vector<long>& lines_b, const std::string& path_b);

/// The data shipped with hexapose that the binary reads.
enum class ShippedData {
  Config,  ///< config/: hexapods/, sensors/, scenarios/, examples/
  Plots,   ///< the plot scripts (apps/plots/*.py in the sources)
};

/// Folder of shipped data, found from the running executable (/proc/self/exe), never from a
/// path compiled in: installed, <exe dir>/../share/hexapose/{config,plots}; in the build tree,
/// the source tree's config/ or apps/plots/, named by the file hexapose-source-dir.txt that the
/// build writes beside the binary (and does not install). Empty when neither exists.
std::filesystem::path shippedDir(ShippedData what);

/// Creates the output folder `path` (and its parents); io::InputError naming it when that fails.
std::filesystem::path makeOutputDir(const std::string& path);

/// Column names of the pose trajectory file.
std::vector<std::string> poseColumns();
/// Column names of the strut lengths file.
std::vector<std::string> lengthColumns();

}  // namespace hexapose::apps
