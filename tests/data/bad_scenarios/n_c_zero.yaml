# expect: controllers[0].loop.n_c: must be >= 1, got 0
# a control horizon of 0 steps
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
      n_p: 20
      n_c: 0
      Q: [1.0, 1.0]
      R: [1.0, 1.0]
