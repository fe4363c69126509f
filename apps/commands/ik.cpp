// hexapose ik: pose trajectory -> strut lengths (closed-form inverse kinematics).
#include <cstdio>
#include <memory>

#include "common.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/progress.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct IkOptions {
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  std::string poses;
  std::string out = "-";
};

int runIk(const IkOptions& o) {
  const Geometry geometry = io::loadGeometry(o.geometry);
  io::PoseCsvStream poses(o.poses);  // row by row: a record of any length streams
  auto columns = lengthColumns();
  columns.push_back("in_stroke");
  io::CsvWriter out(o.out, columns, {"hexapose ik, geometry " + geometry.name + "; lengths in m"});
  int violations = 0;
  int64_t rows = 0;
  io::Progress progress("hexapose ik");
  double t;
  Pose T_b_p;
  while (poses.next(&t, &T_b_p)) {
    if (++rows % 4096 == 0) progress.update(rows, poses.reader().fractionRead());
    const StrutLengths l = inverseKinematics(geometry, T_b_p);
    const unsigned bad = strokeViolations(geometry, l);
    out << t;
    for (int k = 0; k < 6; ++k) out << l[k];
    out << (bad ? 0.0 : 1.0);
    out.endRow();
    if (bad && ++violations <= 10) {
      std::fprintf(stderr, "hexapose ik: %s:%ld: pose outside the stroke [%g, %g] m (struts mask 0x%02x)\n",
                   o.poses.c_str(), poses.line(), geometry.strut_min, geometry.strut_max, bad);
    }
  }
  out.close();
  progress.finish();
  if (violations > 0) {
    std::fprintf(stderr, "hexapose ik: %d of %lld poses outside the stroke\n", violations,
                 static_cast<long long>(rows));
    return 1;
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<IkOptions>();
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML")->capture_default_str();
  sub.add_option("--poses", o->poses, "pose trajectory CSV: t,x,y,z,qw,qx,qy,qz (s, m, unit q_b_p)")->required();
  sub.add_option("--out", o->out, "strut lengths CSV t,l1..l6 (s, m) plus in_stroke; '-' is stdout")
      ->capture_default_str();
  return [o] { return runIk(*o); };
}

const bool registered = registerSubcommand(
    {"ik", "Inverse kinematics: platform poses T_b_p -> six strut lengths [m] (exit 1 if any is out of stroke)",
     setup});

}  // namespace
}  // namespace hexapose::apps
