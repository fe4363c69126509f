/* SPDX-License-Identifier: GPL-2.0-or-later */
/* Helpers shared by the hexapose RTAPI modules (hexaposekins, hexapose_corrector): module
 * parameter parsing and the conversion between LinuxCNC's world coordinates (x, y, z in
 * machine units, a, b, c in degrees, R = Rz(c) Ry(b) Rx(a) as genhexkins) and hexapose's
 * SI pose[7]. Everything here runs at load time or is allocation-free. */
#ifndef HEXAPOSE_RTAPI_COMMON_H
#define HEXAPOSE_RTAPI_COMMON_H

#include <math.h>
#include <stdlib.h>

#include "hexapose/c_api.h"

/* A string module parameter (loadrt MODULE NAME=VALUE): the variable with its default and
 * its RTAPI declaration with its help text, in one line per parameter. The module includes
 * rtapi_app.h, which defines RTAPI_MP_STRING, before it uses this. */
#define HEXAPOSE_MP_STRING(name, default_value, help) \
  static char* name = default_value;                  \
  RTAPI_MP_STRING(name, help)

/* A finite number >= 0 from a module parameter; returns 0 and leaves *value when the text is not one. */
static inline int hexapose_parse_non_negative(const char* text, double* value) {
  char* end = NULL;
  double v;
  if (text == NULL || *text == '\0') return 0;
  v = strtod(text, &end);
  if (end == text || *end != '\0' || !isfinite(v) || !(v >= 0.0)) return 0;
  *value = v;
  return 1;
}

/* An on/off module parameter: "0" or "1"; returns 0 and leaves *value when the text is neither. */
static inline int hexapose_parse_flag(const char* text, int* value) {
  if (text == NULL || (text[0] != '0' && text[0] != '1') || text[1] != '\0') return 0;
  *value = text[0] == '1';
  return 1;
}

/* Parses a positive, finite scale such as "1000" (machine units per metre); 0 on error. */
static inline double hexapose_parse_scale(const char* text) {
  double value = 0.0;
  return hexapose_parse_non_negative(text, &value) && value > 0.0 ? value : 0.0;
}

/* World coordinates (machine units, degrees) to pose[7] [m]. */
static inline void hexapose_world_to_pose(double x, double y, double z, double a, double b, double c,
                                          double length_scale, double angle_scale, double pose[7]) {
  const double xyz_rpy[6] = {x / length_scale, y / length_scale, z / length_scale,
                             a / angle_scale,  b / angle_scale,  c / angle_scale};
  hexapose_pose_from_rpy(xyz_rpy, pose);
}

/* pose[7] [m] to world coordinates (machine units, angle units). */
static inline void hexapose_pose_to_world(const double pose[7], double length_scale, double angle_scale,
                                          double world[6]) {
  double xyz_rpy[6];
  int k;
  hexapose_pose_to_rpy(pose, xyz_rpy);
  for (k = 0; k < 3; ++k) {
    world[k] = xyz_rpy[k] * length_scale;
    world[3 + k] = xyz_rpy[3 + k] * angle_scale;
  }
}

#endif
