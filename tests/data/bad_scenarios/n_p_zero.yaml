# expect: controllers[0].loop.n_p: must be >= 1, got 0
# a prediction horizon of 0 steps
name: bad
duration_s: 6.0
plants: [linear]
model: f16_longitudinal
controllers:
  - name: impc
    type: impc
    dt_s: 0.05
    loop:
      cvs: [h_m, v_mps]
      n_p: 0
      n_c: 3
      Q: [1.0, 1.0]
      R: [1.0, 1.0]
