# expect: controllers[0].loop.n_p: expected an integer, got a number 20.5
# a fractional number of steps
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
      n_p: 20.5
      n_c: 3
      Q: [1.0, 1.0]
      R: [1.0, 1.0]
