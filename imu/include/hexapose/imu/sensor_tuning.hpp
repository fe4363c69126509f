#pragma once
/// What a sensor's data sheet (a SensorModel, sensor_model.hpp) tells the reduction chain:
/// its analog output in SI units, and the smoother's noise model and response lag. One place
/// for each rule, so that `reduce`, `paper` and the estimator's tuning agree.
///
/// Slow bias as a random walk: a first-order Gauss-Markov bias of standard deviation B and
/// correlation time tau has the driving density sqrt(2 B^2 / tau) [u/sqrt(s)]; over times
/// short against tau it is that random walk, so a filter that models the bias as a random
/// walk of density K adds the two in quadrature: K_eq = sqrt(K^2 + 2 B^2 / tau).
#include "hexapose/imu/bias_model.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "hexapose/imu/sensor_model.hpp"

namespace hexapose::imu {

/// K_eq = sqrt(K^2 + 2 B^2 / tau) [u/sqrt(s)] of one axis (the Gauss-Markov part is 0 where
/// B or tau is not > 0).
double equivalentBiasRandomWalk(const AxisErrors& axis);

/// The SI value [u] of an analog output reading `volts` [V]: (volts - v0) / s.
/// Precondition: v.sensitivity != 0 (SensorModel::isValid checks it).
double voltsToSi(const VoltageOutput& v, double volts);

/// A drift model fitted to a record in volts (imu::fitBiasModel on `t, volts`) in SI units:
/// c0 -> voltsToSi(c0), c1 -> c1 / s; T and t0 unchanged.
BiasModel biasModelToSi(const BiasModel& model_volts, const VoltageOutput& v);

/// Sets the smoother's noise model and the lag to undo from axis 0 of a sensor sampled at
/// rate_hz [Hz]: accel_noise_density = N (floored at 1e-7 m/s^2/sqrt(Hz): a smoother must not
/// trust an ideal sensor infinitely), bias_random_walk = K_eq, sensor_delay_s = the band
/// limit's exact group delay (bandLimitGroupDelay). Other fields are left as they are.
void tuneReduceFromSensor(const SensorModel& sensor, double rate_hz, ReduceOptions* options);

}  // namespace hexapose::imu
