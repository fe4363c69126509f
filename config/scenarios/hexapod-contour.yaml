# Continuous work without rests (issue 10): a 60 s circular TCP contour of the machine-tool
# hexapod, radius 50 mm at 0.1 m/s, with a 2 degree tilt oscillation, that never stops.
name: hexapod-contour
kind: hexapod
description: >
  Rest 0.5 s, then the TCP runs a circle of 50 mm radius in the x-y plane of b at 0.1 m/s
  (2 rad/s, 19 turns, 0.2 m/s^2 centripetal) for 60 s, ramping up over the first 2 s and
  never stopping; the attitude oscillates by 2 degrees about x at 0.4 Hz. Same machine as
  hexapod-100mm (the shared plant file).
runs: 1
seed: 2011
plant: ../machines/machine-tool.yaml
sensor: ../sensors/mems-industrial.yaml
sample_rate_hz: 1000
rest_before_s: 0.5
moves:
  - circle:
      radius_m: 0.050           # [m], centre 50 mm along -x of b from the home TCP
      speed_m_s: 0.100          # TCP path speed [m/s]
      duration_s: 60.0          # [s], ramp included
      ramp_s: 2.0               # smooth ramp-up of the angular rate from rest [s]
      tilt_amplitude_deg: 2.0   # attitude oscillation amplitude [deg]
      tilt_frequency_hz: 0.4    # [Hz]
      tilt_axis: [1.0, 0.0, 0.0]   # in the TCP frame
power_on_s: 7200
run_interval_s: 60
zero_input: {duration_s: 7200, rate_hz: 1}
integrator: {method: adams, relative_tolerance: 1.0e-7, absolute_tolerance: 1.0e-9}
