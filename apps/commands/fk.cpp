// hexapose fk: strut lengths -> platform poses by Newton forward kinematics, each row
// seeded by the previous solution (the first by --seed-pose or the home pose).
#include <cstdio>
#include <limits>
#include <memory>

#include "cli_checks.hpp"
#include "common.hpp"
#include "fk_all.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/progress.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct FkCliOptions {
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  std::string lengths;
  std::string out = "-";
  std::string seed_pose;
  int max_iterations = FkOptions{}.max_iterations;
  double tolerance = FkOptions{}.residual_tolerance;
  bool all = false;  // --all: every assembly mode of one set of lengths (fk_all.hpp)
};

int runFk(const FkCliOptions& o) {
  if (o.all) return runFkAll(o.geometry, o.lengths, o.out);
  const Geometry geometry = io::loadGeometry(o.geometry);
  FkOptions options;
  options.max_iterations = o.max_iterations;
  options.residual_tolerance = o.tolerance;
  std::string why;
  if (!options.isValid(&why)) throw io::InputError("--max-iterations/--tolerance: " + why);
  Pose seed = o.seed_pose.empty() ? geometry.T_b_p_home : io::parsePoseText(o.seed_pose, "--seed-pose");
  io::LengthsCsvStream input(o.lengths);  // row by row: a record of any length streams

  auto columns = poseColumns();
  for (const char* c : {"status", "iterations", "residual", "rcond"}) columns.emplace_back(c);
  io::CsvWriter out(o.out, columns,
                    {"hexapose fk, geometry " + geometry.name + "; pose of p in b (m, unit quaternion q_b_p)"});
  int failures = 0;
  int64_t rows = 0;
  io::Progress progress("hexapose fk");
  double t;
  StrutLengths lengths;
  while (input.next(&t, &lengths)) {
    if (++rows % 4096 == 0) progress.update(rows, input.reader().fractionRead());
    Pose T_b_p;
    const FkSummary s = forwardKinematics(geometry, lengths, seed, &T_b_p, options);
    out << t;
    if (s.converged()) {
      const Eigen::Quaterniond q = T_b_p.quaternion();
      out << T_b_p.p.x() << T_b_p.p.y() << T_b_p.p.z() << q.w() << q.x() << q.y() << q.z();
      seed = T_b_p;
    } else {
      // Never a made-up pose: a row that did not converge carries NaN and its status.
      for (int k = 0; k < 7; ++k) out << std::numeric_limits<double>::quiet_NaN();
      ++failures;
      std::fprintf(stderr, "hexapose fk: %s:%ld: did not converge: %s after %d iterations, residual %.3g m%s\n",
                   o.lengths.c_str(), input.line(), toString(s.status), s.iterations, s.residual,
                   s.out_of_stroke ? " (lengths outside the stroke)" : "");
    }
    out.text(toString(s.status)) << static_cast<double>(s.iterations) << s.residual << s.rcond;
    out.endRow();
  }
  out.close();
  progress.finish();
  if (failures > 0) {
    std::fprintf(stderr, "hexapose fk: %d of %lld rows did not converge\n", failures, static_cast<long long>(rows));
    return 1;
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<FkCliOptions>();
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML")->capture_default_str();
  sub.add_option("--lengths", o->lengths, "strut lengths CSV: t,l1..l6 (s, m); with --all: l1,...,l6 [m]")->required();
  CLI::Option* all =
      sub.add_flag("--all", o->all, "all real assembly modes of the lengths l1,...,l6, each with its conditioning");
  sub.add_option("--out", o->out,
                 "pose CSV t,x,y,z,qw,qx,qy,qz plus status,iterations,residual [m],rcond; '-' is stdout")
      ->capture_default_str();
  // The Newton flags are checked here, so that a bad one is named by its flag alone (FkOptions::
  // isValid names both), and refused with --all, whose search has its own starts and ignored them.
  sub.add_option("--seed-pose", o->seed_pose, "seed of row 1: x,y,z,qw,qx,qy,qz (m, unit q_b_p); default home pose")
      ->excludes(all);
  sub.add_option("--max-iterations", o->max_iterations, "Newton iterations per row")
      ->capture_default_str()
      ->check(bound(1.0, false, "an integer"))
      ->excludes(all);
  sub.add_option("--tolerance", o->tolerance, "residual tolerance on max |l_k(T) - l_k| [m]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "a length [m]"))
      ->excludes(all);
  return [o] { return runFk(*o); };
}

const bool registered = registerSubcommand(
    {"fk",
     "Forward kinematics: six strut lengths [m] -> platform pose, Newton on SE(3) seeded by the previous row "
     "(exit 1 if a row does not converge)",
     setup});

}  // namespace
}  // namespace hexapose::apps
