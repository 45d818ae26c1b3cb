# expect: controllers[0].loop.horizons_s[1]: must be > 0 s, got 0
# an efficient-MPC prediction horizon of 0 s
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
      horizons_s: [1.5, 0.0]
      Q: [10.7639, 527.4312]
      R: [20.0, 50.0]
      solver: hildreth
