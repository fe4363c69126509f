model: exponential-drift
unit: m/s^2
c0: -1.1682
c1: 0.0959
time_constant_s: 25418.3
t0_s: 0.0
sigma: {c0: 0.001, c1: 0.002, time_constant_s: 120.0}
residuals: {count: 7200, mean: 0.0, rms: 0.0006, autocorr_lag1: 0.1, autocorr_lag2: 0.02}
status: converged
source: zero.csv
