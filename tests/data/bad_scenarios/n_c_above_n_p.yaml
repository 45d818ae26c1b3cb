# expect: controllers[0].loop.n_c: must be <= n_p = 20 (N_c <= N_p), got 30
# more moves than predicted steps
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
      n_c: 30
      Q: [1.0, 1.0]
      R: [1.0, 1.0]
