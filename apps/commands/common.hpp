#pragma once
/// Small pieces the subcommands share: reading the conventions' pose and length files.
#include <string>
#include <vector>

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

/// Column names of the pose trajectory file.
std::vector<std::string> poseColumns();
/// Column names of the strut lengths file.
std::vector<std::string> lengthColumns();

}  // namespace hexapose::apps
