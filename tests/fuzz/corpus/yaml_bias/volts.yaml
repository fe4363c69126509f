model: exponential-drift
unit: V
c0: 2.5
c1: 0.01
time_constant_s: 3600
t0_s: 0
