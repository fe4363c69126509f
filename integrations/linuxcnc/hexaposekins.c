/* SPDX-License-Identifier: GPL-2.0-or-later */
/* hexaposekins: a LinuxCNC kinematics module for a Gough-Stewart hexapod that loads where
 * genhexkins loads ([KINS]KINEMATICS = hexaposekins geometry=/path/to/hexapod.yaml).
 *
 * Joints 0..5 are the strut lengths, world coordinates the platform pose (x, y, z in machine
 * units, a, b, c in degrees, R = Rz(c) Ry(b) Rx(a), the platform frame p in the base frame b,
 * as genhexkins). Inverse kinematics is hexapose's closed form; forward kinematics is
 * hexapose's Newton on SE(3) with the analytic Jacobian (hexapose/c_api.h, hexapose_fk),
 * seeded by the world position LinuxCNC passes in (its previous one), as genhexkins does.
 *
 * Module parameters (all read in rtapi_app_main; a bad one fails the load with one line
 * naming the parameter, or the file and key):
 *   geometry=PATH      hexapod geometry YAML (default: hexapose's machine-tool.yaml)
 *   length_scale=S     machine units per metre (default 1000: mm)
 * Pins (genhexkins's names where they mean the same):
 *   hexaposekins.last-iterations   u32 out  Newton iterations of the last FK
 *   hexaposekins.max-iterations    u32 out  most iterations of a converged FK this session
 *   hexaposekins.limit-iterations  u32 in   iteration limit (default 20)
 *   hexaposekins.fwd-kins-fail     bit out  the last FK did not converge
 *   hexaposekins.fk-status         s32 out  hexapose_fk_status of the last FK
 *   hexaposekins.fk-residual       float out  its max strut length residual [machine units]
 * Non-convergence is reported as genhexkins does: fwd-kins-fail set, the world position left
 * as it was, and a negative return code (-5: iteration limit, -1: singular or NaN). */
#include <errno.h>

#include "hal.h"
#include "hexapose_rtapi_common.h"
#include "kinematics.h"
#include "rtapi.h"
#include "rtapi_app.h"
#include "rtapi_math.h"
#include "rtapi_string.h"

MODULE_LICENSE("GPL");
MODULE_AUTHOR("hexapose");
MODULE_DESCRIPTION("Hexapod kinematics by hexapose (SE(3) Newton FK, closed-form IK)");

HEXAPOSE_MP_STRING(geometry, "", "hexapod geometry YAML (default: hexapose's machine-tool.yaml)");
HEXAPOSE_MP_STRING(length_scale, "1000", "machine units per metre (1000: mm)");

struct haldata {
  hal_u32_t* last_iterations;
  hal_u32_t* max_iterations;
  hal_u32_t* limit_iterations;
  hal_bit_t* fwd_kins_fail;
  hal_s32_t* fk_status;
  hal_float_t* fk_residual;
};

static struct haldata* haldata = NULL;
static hexapose_geometry* kins_geometry = NULL;
static double kins_length_scale = 1000.0;
static int comp_id = -1;

static const double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

int kinematicsForward(const double* joints, EmcPose* world, const KINEMATICS_FORWARD_FLAGS* fflags,
                      KINEMATICS_INVERSE_FLAGS* iflags) {
  double lengths[6], seed[7], pose[7], out[6];
  hexapose_fk_options options;
  hexapose_fk_summary summary;
  int k;
  (void)fflags;
  (void)iflags;
  for (k = 0; k < 6; ++k) lengths[k] = joints[k] / kins_length_scale;
  hexapose_world_to_pose(world->tran.x, world->tran.y, world->tran.z, world->a, world->b, world->c, kins_length_scale,
                         kDegreesPerRadian, seed);
  hexapose_fk_options_default(&options);
  if (*haldata->limit_iterations > 0) options.max_iterations = (int)*haldata->limit_iterations;
  /* a non-finite seed (no previous position) starts from the home pose */
  for (k = 0; k < 7; ++k) {
    if (!isfinite(seed[k])) {
      hexapose_fk(kins_geometry, lengths, NULL, &options, pose, &summary);
      break;
    }
  }
  if (k == 7) hexapose_fk(kins_geometry, lengths, seed, &options, pose, &summary);
  *haldata->last_iterations = (hal_u32_t)summary.iterations;
  *haldata->fk_status = summary.status;
  *haldata->fk_residual = summary.residual * kins_length_scale;
  if (summary.status != HEXAPOSE_FK_CONVERGED) {
    *haldata->fwd_kins_fail = 1;
    return summary.status == HEXAPOSE_FK_MAX_ITERATIONS ? -5 : -1;
  }
  *haldata->fwd_kins_fail = 0;
  if ((hal_u32_t)summary.iterations > *haldata->max_iterations) *haldata->max_iterations = summary.iterations;
  hexapose_pose_to_world(pose, kins_length_scale, kDegreesPerRadian, out);
  world->tran.x = out[0];
  world->tran.y = out[1];
  world->tran.z = out[2];
  world->a = out[3];
  world->b = out[4];
  world->c = out[5];
  return 0;
}

int kinematicsInverse(const EmcPose* world, double* joints, const KINEMATICS_INVERSE_FLAGS* iflags,
                      KINEMATICS_FORWARD_FLAGS* fflags) {
  double pose[7], lengths[6];
  int k;
  (void)iflags;
  (void)fflags;
  hexapose_world_to_pose(world->tran.x, world->tran.y, world->tran.z, world->a, world->b, world->c, kins_length_scale,
                         kDegreesPerRadian, pose);
  if (hexapose_ik(kins_geometry, pose, lengths, NULL) != HEXAPOSE_OK) return -1;
  for (k = 0; k < 6; ++k) joints[k] = lengths[k] * kins_length_scale;
  return 0;
}

int kinematicsHome(EmcPose* world, double* joints, KINEMATICS_FORWARD_FLAGS* fflags, KINEMATICS_INVERSE_FLAGS* iflags) {
  *fflags = 0;
  *iflags = 0;
  return kinematicsForward(joints, world, fflags, iflags);
}

KINEMATICS_TYPE kinematicsType(void) { return KINEMATICS_BOTH; }

KINS_NOT_SWITCHABLE

EXPORT_SYMBOL(kinematicsType);
EXPORT_SYMBOL(kinematicsForward);
EXPORT_SYMBOL(kinematicsInverse);
EXPORT_SYMBOL(kinematicsHome);

int rtapi_app_main(void) {
  char default_path[4096];
  const char* path = geometry;
  int res = 0;
  kins_length_scale = hexapose_parse_scale(length_scale);
  if (kins_length_scale == 0.0) {
    rtapi_print_msg(RTAPI_MSG_ERR, "hexaposekins: parameter length_scale='%s': expected a positive number\n",
                    length_scale);
    return -EINVAL;
  }
  if (path == NULL || *path == '\0') {
    if (hexapose_default_geometry_path(default_path, sizeof default_path) != HEXAPOSE_OK) {
      rtapi_print_msg(RTAPI_MSG_ERR, "hexaposekins: parameter geometry not given and %s\n",
                      hexapose_last_error_message());
      return -EINVAL;
    }
    path = default_path;
  }
  if (hexapose_geometry_load(path, &kins_geometry) != HEXAPOSE_OK) {
    rtapi_print_msg(RTAPI_MSG_ERR, "hexaposekins: %s\n", hexapose_last_error_message());
    return -EINVAL;
  }
  comp_id = hal_init("hexaposekins");
  if (comp_id < 0) goto fail_geometry;
  haldata = hal_malloc(sizeof(struct haldata));
  if (haldata == NULL) goto fail;
  if ((res = hal_pin_u32_newf(HAL_OUT, &haldata->last_iterations, comp_id, "hexaposekins.last-iterations")) < 0 ||
      (res = hal_pin_u32_newf(HAL_OUT, &haldata->max_iterations, comp_id, "hexaposekins.max-iterations")) < 0 ||
      (res = hal_pin_u32_newf(HAL_IN, &haldata->limit_iterations, comp_id, "hexaposekins.limit-iterations")) < 0 ||
      (res = hal_pin_bit_newf(HAL_OUT, &haldata->fwd_kins_fail, comp_id, "hexaposekins.fwd-kins-fail")) < 0 ||
      (res = hal_pin_s32_newf(HAL_OUT, &haldata->fk_status, comp_id, "hexaposekins.fk-status")) < 0 ||
      (res = hal_pin_float_newf(HAL_OUT, &haldata->fk_residual, comp_id, "hexaposekins.fk-residual")) < 0) {
    goto fail;
  }
  *haldata->last_iterations = 0;
  *haldata->max_iterations = 0;
  *haldata->limit_iterations = 20;
  *haldata->fwd_kins_fail = 0;
  *haldata->fk_status = 0;
  *haldata->fk_residual = 0.0;
  hal_ready(comp_id);
  rtapi_print_msg(RTAPI_MSG_INFO, "hexaposekins: geometry %s, %g machine units per metre\n", path, kins_length_scale);
  return 0;
fail:
  hal_exit(comp_id);
fail_geometry:
  rtapi_print_msg(RTAPI_MSG_ERR, "hexaposekins: HAL setup failed (%d)\n", res);
  hexapose_geometry_free(kins_geometry);
  kins_geometry = NULL;
  return -EINVAL;
}

void rtapi_app_exit(void) {
  if (comp_id >= 0) hal_exit(comp_id);
  hexapose_geometry_free(kins_geometry);
  kins_geometry = NULL;
}
