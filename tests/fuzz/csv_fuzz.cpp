// libFuzzer target: the CSV readers, one column layout per build (HEXAPOSE_FUZZ_LAYOUT):
//   0 pose `t,x,y,z,qw,qx,qy,qz` (ik, estimate --truth)   1 lengths `t,l1..l6` (fk, estimate)
//   2 IMU `t,ax..wz` (estimate, allan)                    3 accelerometer `t,a` / `t,volts` (reduce)
//   4 position `t,x` (reduce --encoder)                    5 streaming reader + zero-input `t,a|volts` (bias-fit,
//   allan)
#include <array>

#include "commands/common.hpp"
#include "fuzz_common.hpp"
#include "hexapose/io/accel_csv.hpp"
#include "hexapose/io/csv.hpp"

#ifndef HEXAPOSE_FUZZ_LAYOUT
#error "define HEXAPOSE_FUZZ_LAYOUT"
#endif

namespace {
using namespace hexapose;

[[maybe_unused]] imu::SensorModel voltageSensor() {  // used by the accel layout only
  imu::SensorModel s = imu::idealSensor(1);
  s.voltage.enabled = true;
  s.voltage.zero_output = 2.5;
  s.voltage.sensitivity = 0.1 / 9.80665;
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::writeInput(data, size, "input.csv");
  fuzz::expectOnlyInputErrors(path, [&] {
#if HEXAPOSE_FUZZ_LAYOUT == 0
    (void)apps::readPoseCsv(path);
#elif HEXAPOSE_FUZZ_LAYOUT == 1
    (void)apps::readLengthsCsv(path);
#elif HEXAPOSE_FUZZ_LAYOUT == 2
    (void)apps::readImuCsv(path);
#elif HEXAPOSE_FUZZ_LAYOUT == 3
    static const imu::SensorModel sensor = voltageSensor();
    (void)io::readAccelCsv(path, &sensor, 3);
#elif HEXAPOSE_FUZZ_LAYOUT == 4
    std::vector<double> t, x;
    io::readPositionCsv(path, &t, &x);
#elif HEXAPOSE_FUZZ_LAYOUT == 5
    bool has_a = false;
    {
      io::CsvReader probe(path, {"t"});
      has_a = probe.hasColumn("a");
      std::array<double, 1> row;
      while (probe.next(row)) {
      }
    }
    const io::CsvColumns c = io::readCsvColumns(path, {"t", has_a ? "a" : "volts"});
    io::requireStrictlyIncreasingTime(c, 0, path);
#endif
  });
  return 0;
}
