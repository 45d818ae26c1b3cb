# expect: controllers[0].limits.throttle.rate_max_per_s: 5e-08 per s moves the surface by at most 5e-10 per step of controllers[0].dt_s = 0.01 s
# a per-controller throttle rate limit too small for its 0.01 s step
name: bad
duration_s: 6.0
plants: [linear]
model: f16_longitudinal
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      cvs: [h_m, v_mps]
      horizons_s: [1.5, 2.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
    limits:
      throttle: {rate_max_per_s: 5.0e-8}
