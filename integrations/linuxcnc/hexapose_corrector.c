/* SPDX-License-Identifier: GPL-2.0-or-later */
/* hexapose_corrector: a realtime HAL component that runs hexapose's PoseCorrector
 * (fusion::PoseCorrector through hexapose/c_api.h) once per thread cycle: IMU sample, six
 * joint (strut length) feedbacks and the commanded pose in; the fused platform pose, the six
 * strut corrections, the status and the FK iterations out.
 *
 *   loadrt hexapose_corrector geometry=hexapod.yaml [sensor=imu.yaml rate_hz=1000 [band_limit_inverse=1]]
 *          [machine=machine.yaml [process_force_sigma=25]] [length_scale=1000] [angle_scale=57.29577951308232]
 *   addf hexapose-corrector.update servo-thread
 *
 * Everything that reads files or allocates happens in rtapi_app_main; a missing or invalid
 * file fails the load with one line naming the file and key, and nothing is left behind.
 * The thread function allocates nothing, blocks on nothing and cannot throw (the C API's
 * step is allocation-free and noexcept). The sample time is the cycle count times the
 * thread period.
 *
 * Pins (lengths in machine units: length_scale per metre; angles a, b, c in angle units:
 * angle_scale per radian, degrees by default; R = Rz(c) Ry(b) Rx(a) as genhexkins):
 *   in  float joint.N.fb (N = 0..5)   measured strut lengths
 *   in  float imu.ax imu.ay imu.az    specific force in the IMU frame [m/s^2]
 *   in  float imu.wx imu.wy imu.wz    angular rate in the IMU frame [rad/s]
 *   in  float cmd.x cmd.y cmd.z cmd.a cmd.b cmd.c   commanded platform pose
 *   in  bit   reset                   while true (and on the first cycle) the corrector is
 *                                     re-initialised at rest from this cycle's inputs
 *   out float correction.N            strut corrections: add to the commanded joint positions
 *   out float pose.x .. pose.c        fused platform pose
 *   out s32   status                  hexapose_corrector_status (0 ok; see c_api.h)
 *   out s32   fk-iterations           Newton iterations of this cycle's FK
 *   out bit   initialised             the corrector has been reset and is running
 * On a reset cycle the corrections are 0 and pose.* is the commanded pose. */
#include <errno.h>

#include "hal.h"
#include "hexapose_rtapi_common.h"
#include "rtapi.h"
#include "rtapi_app.h"

MODULE_LICENSE("GPL");
MODULE_AUTHOR("hexapose");
MODULE_DESCRIPTION("hexapose pose corrector: IMU + strut encoders -> fused pose and strut corrections");

HEXAPOSE_MP_STRING(geometry, "", "hexapod geometry YAML (default: hexapose's machine-tool.yaml)");
HEXAPOSE_MP_STRING(sensor, "",
                   "six-axis IMU sensor YAML for the EKF noise and filter delay (default: library defaults)");
HEXAPOSE_MP_STRING(rate_hz, "1000", "IMU sample rate for the sensor file's noise terms [Hz]");
HEXAPOSE_MP_STRING(band_limit_inverse, "0",
                   "1: undo the sensor's band limit by its inverse FIR, not a first-order lead (needs sensor=)");
HEXAPOSE_MP_STRING(machine, "", "machine.yaml from hexapose commission (optional)");
HEXAPOSE_MP_STRING(process_force_sigma, "0",
                   "a process force on the tool while cutting [N, 1-sigma per axis of b; needs machine=]");
HEXAPOSE_MP_STRING(length_scale, "1000", "machine units per metre (1000: mm)");
HEXAPOSE_MP_STRING(angle_scale, "57.29577951308232", "angle units per radian (57.29...: degrees)");

struct haldata {
  hal_float_t* joint_fb[6];
  hal_float_t* imu[6];
  hal_float_t* cmd[6];
  hal_bit_t* reset;
  hal_float_t* correction[6];
  hal_float_t* pose[6];
  hal_s32_t* status;
  hal_s32_t* fk_iterations;
  hal_bit_t* initialised;
};

static struct haldata* haldata = NULL;
static hexapose_corrector* corrector = NULL;
static double corrector_length_scale = 1000.0, corrector_angle_scale = 1.0;
static long long cycles = 0;
static int comp_id = -1;

static void update(void* arg, long period) {
  struct haldata* d = (struct haldata*)arg;
  hexapose_imu_sample imu;
  hexapose_corrector_output out;
  double lengths[6], commanded[7], world[6];
  int k, status;
  imu.t = (double)cycles * ((double)period * 1e-9);
  ++cycles;
  for (k = 0; k < 3; ++k) {
    imu.f[k] = *d->imu[k];
    imu.w[k] = *d->imu[3 + k];
  }
  for (k = 0; k < 6; ++k) lengths[k] = *d->joint_fb[k] / corrector_length_scale;
  hexapose_world_to_pose(*d->cmd[0], *d->cmd[1], *d->cmd[2], *d->cmd[3], *d->cmd[4], *d->cmd[5], corrector_length_scale,
                         corrector_angle_scale, commanded);
  if (*d->reset || !*d->initialised) {
    status = hexapose_corrector_reset(corrector, &imu, lengths, commanded);
    *d->initialised = status == HEXAPOSE_CORRECTOR_OK;
    *d->status = status;
    *d->fk_iterations = 0;
    for (k = 0; k < 6; ++k) {
      *d->correction[k] = 0.0;
      *d->pose[k] = *d->cmd[k];
    }
    return;
  }
  status = hexapose_corrector_step(corrector, &imu, lengths, commanded, &out);
  *d->status = status;
  *d->fk_iterations = out.fk.iterations;
  for (k = 0; k < 6; ++k) *d->correction[k] = out.corrections[k] * corrector_length_scale;
  hexapose_pose_to_world(out.pose_fused, corrector_length_scale, corrector_angle_scale, world);
  for (k = 0; k < 6; ++k) *d->pose[k] = world[k];
}

static int makePins(void) {
  static const char* const imu_names[6] = {"ax", "ay", "az", "wx", "wy", "wz"};
  static const char* const pose_names[6] = {"x", "y", "z", "a", "b", "c"};
  int k, r = 0;
  for (k = 0; k < 6 && r == 0; ++k) {
    r = hal_pin_float_newf(HAL_IN, &haldata->joint_fb[k], comp_id, "hexapose-corrector.joint.%d.fb", k);
    if (r == 0) r = hal_pin_float_newf(HAL_IN, &haldata->imu[k], comp_id, "hexapose-corrector.imu.%s", imu_names[k]);
    if (r == 0) r = hal_pin_float_newf(HAL_IN, &haldata->cmd[k], comp_id, "hexapose-corrector.cmd.%s", pose_names[k]);
    if (r == 0) {
      r = hal_pin_float_newf(HAL_OUT, &haldata->correction[k], comp_id, "hexapose-corrector.correction.%d", k);
    }
    if (r == 0)
      r = hal_pin_float_newf(HAL_OUT, &haldata->pose[k], comp_id, "hexapose-corrector.pose.%s", pose_names[k]);
  }
  if (r == 0) r = hal_pin_bit_newf(HAL_IN, &haldata->reset, comp_id, "hexapose-corrector.reset");
  if (r == 0) r = hal_pin_s32_newf(HAL_OUT, &haldata->status, comp_id, "hexapose-corrector.status");
  if (r == 0) r = hal_pin_s32_newf(HAL_OUT, &haldata->fk_iterations, comp_id, "hexapose-corrector.fk-iterations");
  if (r == 0) r = hal_pin_bit_newf(HAL_OUT, &haldata->initialised, comp_id, "hexapose-corrector.initialised");
  return r;
}

/* Loads every file and creates the corrector; on failure prints one line and returns < 0. */
static int loadCorrector(void) {
  char default_path[4096];
  const char* path = geometry;
  hexapose_geometry* g = NULL;
  hexapose_corrector_options options;
  hexapose_status s;
  const double rate = hexapose_parse_scale(rate_hz);
  corrector_length_scale = hexapose_parse_scale(length_scale);
  corrector_angle_scale = hexapose_parse_scale(angle_scale);
  if (corrector_length_scale == 0.0 || corrector_angle_scale == 0.0 || rate == 0.0) {
    rtapi_print_msg(
        RTAPI_MSG_ERR,
        "hexapose_corrector: parameter %s: expected a positive number (length_scale='%s', "
        "angle_scale='%s', rate_hz='%s')\n",
        corrector_length_scale == 0.0 ? "length_scale" : (corrector_angle_scale == 0.0 ? "angle_scale" : "rate_hz"),
        length_scale, angle_scale, rate_hz);
    return -EINVAL;
  }
  if (path == NULL || *path == '\0') {
    if (hexapose_default_geometry_path(default_path, sizeof default_path) != HEXAPOSE_OK) {
      rtapi_print_msg(RTAPI_MSG_ERR, "hexapose_corrector: parameter geometry not given and %s\n",
                      hexapose_last_error_message());
      return -EINVAL;
    }
    path = default_path;
  }
  if (hexapose_geometry_load(path, &g) != HEXAPOSE_OK) {
    rtapi_print_msg(RTAPI_MSG_ERR, "hexapose_corrector: %s\n", hexapose_last_error_message());
    return -EINVAL;
  }
  hexapose_corrector_options_default(&options);
  if (!hexapose_parse_non_negative(process_force_sigma, &options.process_force_sigma)) {
    rtapi_print_msg(RTAPI_MSG_ERR,
                    "hexapose_corrector: parameter process_force_sigma: expected a number >= 0 N, got '%s'\n",
                    process_force_sigma);
    hexapose_geometry_free(g);
    return -EINVAL;
  }
  if (!hexapose_parse_flag(band_limit_inverse, &options.band_limit_inverse) ||
      (options.band_limit_inverse && (sensor == NULL || *sensor == '\0'))) {
    rtapi_print_msg(RTAPI_MSG_ERR,
                    "hexapose_corrector: parameter band_limit_inverse: expected 0 or 1 (1 needs sensor=), got '%s'\n",
                    band_limit_inverse);
    hexapose_geometry_free(g);
    return -EINVAL;
  }
  if (sensor != NULL && *sensor != '\0' &&
      hexapose_corrector_options_from_sensor(sensor, rate, &options) != HEXAPOSE_OK) {
    rtapi_print_msg(RTAPI_MSG_ERR, "hexapose_corrector: %s\n", hexapose_last_error_message());
    hexapose_geometry_free(g);
    return -EINVAL;
  }
  if (machine != NULL && *machine != '\0') {
    s = hexapose_corrector_create_with_machine(g, machine, &options, &corrector);
  } else {
    s = hexapose_corrector_create(g, &options, &corrector);
  }
  hexapose_geometry_free(g);
  if (s != HEXAPOSE_OK) {
    rtapi_print_msg(RTAPI_MSG_ERR, "hexapose_corrector: %s\n", hexapose_last_error_message());
    return -EINVAL;
  }
  rtapi_print_msg(RTAPI_MSG_INFO, "hexapose_corrector: geometry %s%s%s%s%s\n", path, *sensor ? ", sensor " : "", sensor,
                  *machine ? ", machine " : "", machine);
  return 0;
}

int rtapi_app_main(void) {
  int r = loadCorrector();
  if (r < 0) return r;
  comp_id = hal_init("hexapose_corrector");
  if (comp_id < 0) {
    r = comp_id;
    goto fail_corrector;
  }
  haldata = hal_malloc(sizeof(struct haldata));
  if (haldata == NULL) {
    r = -ENOMEM;
    goto fail;
  }
  if ((r = makePins()) != 0) goto fail;
  *haldata->reset = 0;
  *haldata->initialised = 0;
  *haldata->status = HEXAPOSE_CORRECTOR_NOT_INITIALISED;
  *haldata->fk_iterations = 0;
  if ((r = hal_export_funct("hexapose-corrector.update", update, haldata, 1, 0, comp_id)) != 0) goto fail;
  hal_ready(comp_id);
  return 0;
fail:
  rtapi_print_msg(RTAPI_MSG_ERR, "hexapose_corrector: HAL setup failed (%d)\n", r);
  hal_exit(comp_id);
fail_corrector:
  hexapose_corrector_free(corrector);
  corrector = NULL;
  return r;
}

void rtapi_app_exit(void) {
  if (comp_id >= 0) hal_exit(comp_id);
  hexapose_corrector_free(corrector);
  corrector = NULL;
}
