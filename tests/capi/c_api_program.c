/* The C API used from C99 (compiled as C): load the default geometry, IK/FK round trips,
 * a few corrector steps at rest, and the error messages of bad geometry files.
 * Usage: hexapose_capi_c_test <machine-tool.yaml>. Exit code 0 when every check holds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hexapose/c_api.h"

static int g_failures = 0;

#define CHECK(condition, ...)                                                       \
  do {                                                                              \
    if (!(condition)) {                                                             \
      ++g_failures;                                                                 \
      fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #condition); \
      fprintf(stderr, __VA_ARGS__);                                                 \
      fprintf(stderr, "\n");                                                        \
    }                                                                               \
  } while (0)

static double maxAbsDiff(const double* a, const double* b, int n) {
  double m = 0.0;
  int k;
  for (k = 0; k < n; ++k) m = fmax(m, fabs(a[k] - b[k]));
  return m;
}

/* Rotation angle [rad] between two unit quaternions (w, x, y, z), from the vector part of
 * conj(qa) * qb (acos of the dot product would lose half the digits near zero). */
static double quaternionAngle(const double* qa, const double* qb) {
  const double w = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
  const double x = qa[0] * qb[1] - qa[1] * qb[0] - qa[2] * qb[3] + qa[3] * qb[2];
  const double y = qa[0] * qb[2] + qa[1] * qb[3] - qa[2] * qb[0] - qa[3] * qb[1];
  const double z = qa[0] * qb[3] - qa[1] * qb[2] + qa[2] * qb[1] - qa[3] * qb[0];
  return 2.0 * atan2(sqrt(x * x + y * y + z * z), fabs(w));
}

static void writeFile(const char* path, const char* text) {
  FILE* f = fopen(path, "w");
  if (f == NULL) {
    fprintf(stderr, "cannot write %s\n", path);
    exit(2);
  }
  fputs(text, f);
  fclose(f);
}

static void testKinematics(const hexapose_geometry* g) {
  double home[7], lmin, lmax;
  int i, failures_before = g_failures;
  CHECK(hexapose_geometry_home(g, home, &lmin, &lmax) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
  CHECK(lmin > 0.0 && lmin < lmax, "stroke %g..%g", lmin, lmax);
  for (i = 0; i < 200; ++i) {
    /* a deterministic sweep of the workspace: +-50 mm, +-5 degrees about home */
    const double s = (double)i / 199.0 * 2.0 - 1.0;
    const double xyz_rpy[6] = {0.05 * s,  0.04 * sin(7.0 * s), home[2] + 0.05 * cos(5.0 * s), 0.08 * sin(3.0 * s),
                               -0.07 * s, 0.09 * cos(2.0 * s)};
    double pose[7], lengths[6], solved[7], back[6], rpy_back[6];
    unsigned out_of_stroke = 99;
    hexapose_fk_summary summary;
    hexapose_pose_from_rpy(xyz_rpy, pose);
    hexapose_pose_to_rpy(pose, rpy_back);
    CHECK(maxAbsDiff(xyz_rpy, rpy_back, 6) < 1e-12, "rpy round trip %g", maxAbsDiff(xyz_rpy, rpy_back, 6));
    CHECK(hexapose_ik(g, pose, lengths, &out_of_stroke) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
    CHECK(out_of_stroke == 0u, "pose %d out of stroke (mask %u)", i, out_of_stroke);
    CHECK(hexapose_fk(g, lengths, NULL, NULL, solved, &summary) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
    CHECK(summary.status == HEXAPOSE_FK_CONVERGED, "pose %d: %s", i, hexapose_fk_status_string(summary.status));
    CHECK(summary.iterations >= 1 && summary.iterations <= 20, "pose %d: %d iterations", i, summary.iterations);
    CHECK(maxAbsDiff(pose, solved, 3) < 1e-9, "pose %d position error %g m", i, maxAbsDiff(pose, solved, 3));
    CHECK(quaternionAngle(pose + 3, solved + 3) < 1e-9, "pose %d rotation error %g rad", i,
          quaternionAngle(pose + 3, solved + 3));
    hexapose_ik(g, solved, back, NULL);
    CHECK(maxAbsDiff(lengths, back, 6) < 1e-11, "pose %d length residual %g m", i, maxAbsDiff(lengths, back, 6));
    if (g_failures > failures_before + 5) return;
  }
  {
    /* unreachable lengths: a status, not a crash */
    const double far[6] = {10.0, 10.0, 10.0, 0.1, 0.1, 0.1};
    double pose[7];
    hexapose_fk_summary summary;
    hexapose_fk_options options;
    hexapose_fk_options_default(&options);
    options.max_iterations = 10;
    CHECK(hexapose_fk(g, far, home, &options, pose, &summary) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
    CHECK(summary.status != HEXAPOSE_FK_CONVERGED, "unreachable lengths converged");
    CHECK(summary.out_of_stroke == 0x3fu, "out_of_stroke mask %u", summary.out_of_stroke);
  }
}

static void testCorrector(const hexapose_geometry* g) {
  hexapose_corrector* c = NULL;
  hexapose_corrector_options options;
  hexapose_corrector_output out;
  hexapose_imu_sample imu = {0.0, {0.0, 0.0, 9.8128}, {0.0, 0.0, 0.0}};
  double home[7], lengths[6], max_correction = 0.0;
  int k, status, ok_steps = 0;
  hexapose_geometry_home(g, home, NULL, NULL);
  hexapose_ik(g, home, lengths, NULL);
  hexapose_corrector_options_default(&options);
  CHECK(options.strut_length_sigma == 0.0 && options.fk.max_iterations > 0,
        "defaults not filled (strut sigma 0: automatic)");
  CHECK(hexapose_corrector_create(g, &options, &c) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
  if (c == NULL) return;
  status = hexapose_corrector_step(c, &imu, lengths, home, &out);
  CHECK(status == HEXAPOSE_CORRECTOR_NOT_INITIALISED, "step before reset: %s",
        hexapose_corrector_status_string(status));
  status = hexapose_corrector_reset(c, &imu, lengths, NULL);
  CHECK(status == HEXAPOSE_CORRECTOR_OK, "reset: %s", hexapose_corrector_status_string(status));
  for (k = 1; k <= 50; ++k) {
    imu.t = k * 1e-3;
    status = hexapose_corrector_step(c, &imu, lengths, home, &out);
    if (status == HEXAPOSE_CORRECTOR_OK) ++ok_steps;
    max_correction = fmax(max_correction, fabs(out.corrections[0]));
    CHECK(fabs(out.t - imu.t) < 1e-15, "output time %g at %g", out.t, imu.t);
  }
  CHECK(ok_steps == 50, "%d of 50 steps ok (last: %s)", ok_steps, hexapose_corrector_status_string(status));
  /* at rest on the home pose the fused pose stays on it and nothing is corrected */
  CHECK(maxAbsDiff(out.pose_fused, home, 3) < 1e-6, "fused pose off home by %g m", maxAbsDiff(out.pose_fused, home, 3));
  CHECK(max_correction < 1e-6, "correction %g m at rest", max_correction);
  CHECK(out.fk.status == HEXAPOSE_FK_CONVERGED, "fk %s", hexapose_fk_status_string(out.fk.status));
  /* a NaN length is a status, not a crash */
  lengths[2] = NAN;
  imu.t += 1e-3;
  status = hexapose_corrector_step(c, &imu, lengths, home, &out);
  CHECK(status != HEXAPOSE_CORRECTOR_OK, "NaN length gave ok");
  CHECK(hexapose_corrector_step(NULL, &imu, lengths, home, &out) == HEXAPOSE_CORRECTOR_INVALID_ARGUMENT, "NULL handle");
  CHECK(strcmp(hexapose_corrector_status_string(HEXAPOSE_CORRECTOR_OK), "ok") == 0, "name of ok: %s",
        hexapose_corrector_status_string(HEXAPOSE_CORRECTOR_OK));
  hexapose_corrector_free(c);
}

static void testErrors(void) {
  hexapose_geometry* g = (hexapose_geometry*)&g_failures; /* must be reset to NULL */
  const char* message;
  const char* bad_path = "capi-bad-geometry.yaml";
  writeFile(bad_path,
            "name: bad\n"
            "base_joints: [[0.5, 0, 0], [0, 0.5, 0], [-0.5, 0, 0], [0, -0.5, 0], [0.3, 0.3, 0], [-0.3, -0.3, 0]]\n"
            "platform_joints: [[0.3, 0, 0], [0, 0.3, 0], [-0.3, 0, 0], [0, -0.3, 0], [0.2, 0.2, 0], [-0.2, -0.2, 0]]\n"
            "strut_length: {min: 0.6, max: 1.1}\n"
            "home_pose: {position: [0, 0, 0.8], rpy_deg: [0, 0, 0]}\n"
            "strut_lenght_typo: 3\n");
  CHECK(hexapose_geometry_load(bad_path, &g) == HEXAPOSE_ERROR_INPUT, "bad file accepted");
  CHECK(g == NULL, "handle not reset on failure");
  message = hexapose_last_error_message();
  printf("bad geometry: %s\n", message);
  CHECK(strstr(message, bad_path) != NULL, "message does not name the file: %s", message);
  CHECK(strstr(message, "strut_lenght_typo") != NULL, "message does not name the key: %s", message);
  remove(bad_path);

  CHECK(hexapose_geometry_load("no-such-dir/missing.yaml", &g) == HEXAPOSE_ERROR_INPUT, "missing file accepted");
  message = hexapose_last_error_message();
  CHECK(strstr(message, "no-such-dir/missing.yaml") != NULL, "message does not name the file: %s", message);
  CHECK(hexapose_geometry_load(NULL, &g) == HEXAPOSE_ERROR_INVALID_ARGUMENT, "NULL path accepted");
  CHECK(hexapose_ik(NULL, NULL, NULL, NULL) == HEXAPOSE_ERROR_INVALID_ARGUMENT, "NULL IK accepted");
}

int main(int argc, char** argv) {
  char default_path[4096];
  hexapose_geometry* g = NULL;
  hexapose_geometry* builtin = NULL;
  double base_file[18], base_builtin[18], platform_file[18], platform_builtin[18];
  if (argc != 2) {
    fprintf(stderr, "usage: %s <machine-tool.yaml>\n", argv[0]);
    return 2;
  }
  printf("hexapose %s C API\n", hexapose_version());
  CHECK(hexapose_default_geometry_path(default_path, sizeof default_path) == HEXAPOSE_OK, "%s",
        hexapose_last_error_message());
  CHECK(hexapose_default_geometry_path(default_path, 4) == HEXAPOSE_ERROR_BUFFER_TOO_SMALL, "tiny buffer accepted");
  CHECK(hexapose_default_geometry_path(default_path, sizeof default_path) == HEXAPOSE_OK, "%s",
        hexapose_last_error_message());
  printf("default geometry: %s\n", default_path);
  CHECK(hexapose_geometry_load(argv[1], &g) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
  if (g == NULL) return 1;
  /* the shipped file and the built-in default are the same machine (to the file's 4 decimals) */
  CHECK(hexapose_geometry_default(&builtin) == HEXAPOSE_OK, "%s", hexapose_last_error_message());
  hexapose_geometry_joints(g, base_file, platform_file);
  hexapose_geometry_joints(builtin, base_builtin, platform_builtin);
  CHECK(maxAbsDiff(base_file, base_builtin, 18) < 1e-6, "base joints differ by %g",
        maxAbsDiff(base_file, base_builtin, 18));
  CHECK(maxAbsDiff(platform_file, platform_builtin, 18) < 1e-6, "platform joints differ by %g",
        maxAbsDiff(platform_file, platform_builtin, 18));
  hexapose_geometry_free(builtin);

  testKinematics(g);
  testCorrector(g);
  testErrors();
  hexapose_geometry_free(g);
  printf("%s: %d failure(s)\n", argv[0], g_failures);
  return g_failures == 0 ? 0 : 1;
}
