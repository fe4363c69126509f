#ifndef HEXAPOSE_C_API_H
#define HEXAPOSE_C_API_H
/// hexapose C API (plain C99): what a C controller, for example a LinuxCNC HAL component,
/// links. Opaque handles, plain arrays, no exception ever crosses it.
///
/// Units and frames are the library's (docs/formats.md): SI (m, s, rad, m/s^2, rad/s);
/// b base frame, p platform frame, i IMU frame. A pose is `double[7]` = x, y, z [m] (p_b_p),
/// qw, qx, qy, qz (unit Hamilton quaternion q_b_p; normalised on input). Strut lengths are
/// `double[6]`, l_1..l_6 [m]. Pose errors use the right perturbation T = T_ref * Exp(xi),
/// xi = (rho [m], phi [rad]).
///
/// Errors: every call that can fail returns a hexapose_status; on anything but HEXAPOSE_OK
/// hexapose_last_error_message() holds one line saying why (the file, line and key for a bad
/// file). The message lives in a thread-local buffer, valid until the next failing call on
/// the same thread. Numerical outcomes (FK not converged, corrector fell back) are not
/// errors: they come back as their own status enums, as in the C++ library.
///
/// Real-time: hexapose_ik, hexapose_fk, hexapose_corrector_reset and hexapose_corrector_step
/// allocate nothing, block on nothing and never throw; loading, creating and freeing do
/// allocate and belong outside the control loop.
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Outcome of an API call.
typedef enum hexapose_status {
  HEXAPOSE_OK = 0,
  HEXAPOSE_ERROR_INVALID_ARGUMENT = 1,  ///< a NULL pointer or an invalid option value
  HEXAPOSE_ERROR_INPUT = 2,             ///< a missing or invalid file (message names file and key)
  HEXAPOSE_ERROR_NOT_FOUND = 3,         ///< the default configuration could not be located
  HEXAPOSE_ERROR_BUFFER_TOO_SMALL = 4,  ///< an output buffer was too small
  HEXAPOSE_ERROR_INTERNAL = 5,          ///< an unexpected failure inside (out of memory, a bug)
} hexapose_status;

/// Outcome of one forward-kinematics solve (hexapose::FkStatus).
typedef enum hexapose_fk_status {
  HEXAPOSE_FK_CONVERGED = 0,       ///< max |l(T) - l_measured| <= residual_tolerance
  HEXAPOSE_FK_MAX_ITERATIONS = 1,  ///< not converged within max_iterations
  HEXAPOSE_FK_SINGULAR = 2,        ///< the Jacobian lost rank on the way
  HEXAPOSE_FK_NON_FINITE = 3,      ///< NaN or Inf in the lengths or the seed, or produced on the way
} hexapose_fk_status;

/// Outcome of one corrector cycle (hexapose::fusion::CorrectorStatus, same numbers; the
/// library may add values after the last one: hexapose_corrector_status_string names any).
typedef enum hexapose_corrector_status {
  HEXAPOSE_CORRECTOR_OK = 0,
  HEXAPOSE_CORRECTOR_IMU_ONLY = 1,              ///< FK did not converge: the IMU prediction alone
  HEXAPOSE_CORRECTOR_MEASUREMENT_REJECTED = 2,  ///< FK pose failed the gate: the IMU prediction
  HEXAPOSE_CORRECTOR_CORRECTION_CLAMPED = 3,    ///< corrections exceeded max_strut_correction
  HEXAPOSE_CORRECTOR_NON_FINITE = 4,            ///< NaN/Inf in the inputs or state; outputs invalid
  HEXAPOSE_CORRECTOR_NOT_INITIALISED = 5,       ///< step before reset
  HEXAPOSE_CORRECTOR_ENCODER_FALLBACK = 6,      ///< published pose is the encoder FK + bounded correction
  HEXAPOSE_CORRECTOR_STRUT_SKIPPED = 7,         ///< one or more struts NaN or gated out
  HEXAPOSE_CORRECTOR_IMU_FAULT = 8,             ///< non-finite IMU sample: the previous one held
  HEXAPOSE_CORRECTOR_TIME_GAP = 9,              ///< dropped samples
  HEXAPOSE_CORRECTOR_BAD_TIME_STEP = 10,        ///< time not after the previous sample
  HEXAPOSE_CORRECTOR_IMU_SATURATED = 11,        ///< an IMU axis at its range
  HEXAPOSE_CORRECTOR_SINGULAR_JACOBIAN = 12,    ///< the flex could not be predicted
  HEXAPOSE_CORRECTOR_COMMAND_NON_FINITE = 13,   ///< non-finite commanded pose: corrections are zero
  HEXAPOSE_CORRECTOR_INVALID_ARGUMENT = 100,    ///< C API only: a NULL handle or array
} hexapose_corrector_status;

typedef struct hexapose_geometry hexapose_geometry;    ///< an immutable hexapod geometry
typedef struct hexapose_corrector hexapose_corrector;  ///< one PoseCorrector and its state

/// The last error of this thread, one line ("" when none). Never NULL.
const char* hexapose_last_error_message(void);
/// The library version, e.g. "0.2.0".
const char* hexapose_version(void);
const char* hexapose_fk_status_string(int status);         ///< "converged", ...; "unknown" otherwise
const char* hexapose_corrector_status_string(int status);  ///< "ok", ...; "unknown" otherwise

/* ---- geometry ---------------------------------------------------------------------- */

/// Writes the path of the shipped default geometry (hexapods/machine-tool.yaml) into `buffer`:
/// under $HEXAPOSE_CONFIG_DIR if set, else the installed share/hexapose/config, else the
/// source tree the library was built from. HEXAPOSE_ERROR_NOT_FOUND if none exists.
hexapose_status hexapose_default_geometry_path(char* buffer, size_t size);
/// Loads and validates a geometry YAML file. On failure *geometry is NULL and the message
/// names the file, line and key.
hexapose_status hexapose_geometry_load(const char* path, hexapose_geometry** geometry);
/// The built-in default machine-tool geometry (the numbers of machine-tool.yaml).
hexapose_status hexapose_geometry_default(hexapose_geometry** geometry);
void hexapose_geometry_free(hexapose_geometry* geometry);  ///< NULL is fine
/// Base joints B_k in b and platform joints P_k in p [m], row k-1 = (x, y, z); either may be NULL.
hexapose_status hexapose_geometry_joints(const hexapose_geometry* geometry, double base_b[18], double platform_p[18]);
/// Home pose (double[7]) and the strut stroke [m]; any output may be NULL.
hexapose_status hexapose_geometry_home(const hexapose_geometry* geometry, double home_pose[7], double* strut_min,
                                       double* strut_max);

/* ---- poses ------------------------------------------------------------------------- */

/// (x, y, z, roll, pitch, yaw) [m, rad], R = Rz(yaw) Ry(pitch) Rx(roll), to a pose[7].
void hexapose_pose_from_rpy(const double xyz_rpy[6], double pose[7]);
/// pose[7] to (x, y, z, roll, pitch, yaw), pitch in [-pi/2, pi/2].
void hexapose_pose_to_rpy(const double pose[7], double xyz_rpy[6]);

/* ---- kinematics -------------------------------------------------------------------- */

/// Strut lengths of a pose. `out_of_stroke` (may be NULL) gets bit k-1 set when strut k is
/// outside the stroke. Allocation-free.
hexapose_status hexapose_ik(const hexapose_geometry* geometry, const double pose[7], double lengths[6],
                            unsigned* out_of_stroke);

/// Newton FK options (hexapose::FkOptions).
typedef struct hexapose_fk_options {
  double residual_tolerance;  ///< on max_k |l_k(T) - l_k| [m]
  int max_iterations;
  double singular_rcond;     ///< reciprocal condition (1-norm) below which J is singular
  double max_step_position;  ///< per-iteration cap on |rho| [m]
  double max_step_rotation;  ///< per-iteration cap on |phi| [rad]
} hexapose_fk_options;

/// Summary of one FK solve (hexapose::FkSummary).
typedef struct hexapose_fk_summary {
  int status;  ///< a hexapose_fk_status
  int iterations;
  double residual;         ///< final max_k |l_k(T) - l_k| [m]
  double rcond;            ///< reciprocal condition of the last Jacobian
  unsigned out_of_stroke;  ///< bit k-1: input length k outside the stroke
} hexapose_fk_summary;

void hexapose_fk_options_default(hexapose_fk_options* options);
/// FK of `lengths` from `seed_pose` (NULL: the home pose); `options` NULL: defaults. `pose`
/// gets the last iterate (the solution when summary->status is HEXAPOSE_FK_CONVERGED).
/// Returns HEXAPOSE_OK whenever the solve ran, whatever its status. Allocation-free.
hexapose_status hexapose_fk(const hexapose_geometry* geometry, const double lengths[6], const double seed_pose[7],
                            const hexapose_fk_options* options, double pose[7], hexapose_fk_summary* summary);

/* ---- the pose corrector (fusion::PoseCorrector) ------------------------------------- */

/// The controller-relevant subset of fusion::CorrectorOptions; everything else keeps the
/// library's defaults. Fill with hexapose_corrector_options_default first.
typedef struct hexapose_corrector_options {
  double accel_noise_density;       ///< [m/s^2/sqrt(Hz)]
  double gyro_noise_density;        ///< [rad/s/sqrt(Hz)]
  double accel_bias_random_walk;    ///< [m/s^3/sqrt(Hz)]
  double gyro_bias_random_walk;     ///< [rad/s^2/sqrt(Hz)]
  double initial_rotation_sigma;    ///< [rad]
  double initial_velocity_sigma;    ///< [m/s]
  double initial_position_sigma;    ///< [m]
  double initial_accel_bias_sigma;  ///< [m/s^2]
  double initial_gyro_bias_sigma;   ///< [rad/s]
  hexapose_fk_options fk;
  double platform_mass;         ///< strut compliance model [kg]; 0 disables
  double strut_stiffness;       ///< [N/m]; 0 disables
  double imu_delay;             ///< group delay of the IMU's band limit [s]; 0 off
  double strut_length_sigma;    ///< 1-sigma of an encoder reading [m]; 0 (the default): automatic (below)
  double max_strut_correction;  ///< [m]
  double accel_range;           ///< IMU saturation level [m/s^2]; 0 = not checked
  double gyro_range;            ///< [rad/s]; 0 = not checked
  /// A process force on the tool (a cut) [N, 1-sigma per axis of b]: its strut flex enters the
  /// readings' noise (needs a machine file's flex model); 0 (the default): none.
  double process_force_sigma;
  /// The accelerometer's band limit as the sensor file states it [Hz] (its -3 dB frequency; 0:
  /// none) and the IMU rate the noise terms were derived for [Hz] (0: none given): what
  /// band_limit_inverse designs its FIR from. hexapose_corrector_options_from_sensor sets both.
  double imu_band_limit_hz;
  double imu_rate_hz;
  /// Nonzero: each IMU sample passes through the FIR that undoes the sensor's band limit
  /// (fusion::imuBandLimitInverse of imu_band_limit_hz at imu_rate_hz, designed by
  /// hexapose_corrector_create) in place of imu_delay's first-order lead, as `hexapose estimate
  /// --band-limit-inverse` (CorrectorOptions::imu_band_limit_inverse); without a band limit the
  /// FIR is the identity. 0 (the default): off.
  int band_limit_inverse;
} hexapose_corrector_options;

void hexapose_corrector_options_default(hexapose_corrector_options* options);
/// Sets the EKF noise terms, imu_delay, the IMU ranges, imu_band_limit_hz and imu_rate_hz from
/// a six-axis sensor YAML at `rate_hz` [Hz], as `hexapose estimate --sensor` does; other fields
/// (band_limit_inverse among them) are left as they are.
hexapose_status hexapose_corrector_options_from_sensor(const char* sensor_yaml_path, double rate_hz,
                                                       hexapose_corrector_options* options);

/// One six-axis IMU sample: time [s], specific force f_i [m/s^2], rate w_i [rad/s], in i.
typedef struct hexapose_imu_sample {
  double t;
  double f[3];
  double w[3];
} hexapose_imu_sample;

/// Outputs of one corrector cycle.
typedef struct hexapose_corrector_output {
  double t;                  ///< [s]
  double pose_fused[7];      ///< fused platform pose T_b_p
  double p_b_tcp[3];         ///< fused TCP position in b [m]
  double xi_error[6];        ///< T_fused = T_commanded * Exp(xi)
  double corrections[6];     ///< strut corrections: add to the commanded lengths [m]
  double pose_predicted[7];  ///< strapdown prediction (the FK seed)
  double pose_fk[7];         ///< FK of the measured lengths
  hexapose_fk_summary fk;    ///< that FK's summary
  int fk_used_fallback;      ///< 1 when FK was seeded by the previous pose instead
} hexapose_corrector_output;

/// Creates a corrector for `geometry` (copied; the geometry may be freed afterwards);
/// `options` NULL means the defaults. As `hexapose estimate` derives them: strut_length_sigma
/// 0 is automatic (the machine file's encoder_resolution / sqrt(12) when it states one and has
/// a flex model, else 20 um), and a gyro quiet against the encoders gets the holding-gyro
/// options (fusion::adaptToHoldingGyro: e.g. the navigation-grade IMU with a machine file).
hexapose_status hexapose_corrector_create(const hexapose_geometry* geometry, const hexapose_corrector_options* options,
                                          hexapose_corrector** corrector);
/// The same with a machine model read from a machine.yaml (`hexapose commission` writes it).
hexapose_status hexapose_corrector_create_with_machine(const hexapose_geometry* geometry, const char* machine_yaml_path,
                                                       const hexapose_corrector_options* options,
                                                       hexapose_corrector** corrector);
void hexapose_corrector_free(hexapose_corrector* corrector);  ///< NULL is fine

/// Starts at rest from the first IMU sample and the encoder lengths; `seed_pose` NULL: the
/// geometry's home pose. Returns a hexapose_corrector_status. Allocation-free.
int hexapose_corrector_reset(hexapose_corrector* corrector, const hexapose_imu_sample* imu, const double lengths[6],
                             const double seed_pose[7]);
/// One control cycle: IMU sample, measured lengths, commanded pose. Returns a
/// hexapose_corrector_status; `out` may be NULL. Allocation-free, never blocks.
int hexapose_corrector_step(hexapose_corrector* corrector, const hexapose_imu_sample* imu, const double lengths[6],
                            const double commanded_pose[7], hexapose_corrector_output* out);

#ifdef __cplusplus
}
#endif
#endif
