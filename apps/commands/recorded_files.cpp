#include "recorded_files.hpp"

namespace hexapose::apps {

void addRecordedFileFlags(CLI::App& sub, RecordedFiles* files) {
  sub.add_option("--imu", files->imu, "recorded six-axis IMU CSV t,ax,ay,az,wx,wy,wz [s, m/s^2, rad/s]");
  sub.add_option("--encoders", files->encoders,
                 "recorded encoder lengths CSV t,l1..l6 [s, m], the same times as --imu");
  sub.add_option("--commanded", files->commanded, "commanded lengths CSV t,l1..l6 [s, m], the same times as --imu");
  sub.add_option("--geometry", files->geometry, "hexapod geometry YAML of the recorded files")->capture_default_str();
}

}  // namespace hexapose::apps
