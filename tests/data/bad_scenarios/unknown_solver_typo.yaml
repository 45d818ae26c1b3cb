# expect: controllers[0].loop.solver: 'hildret': expected one of hildreth
# expect: (did you mean 'hildreth'?)
# a misspelt solver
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
      solver: hildret
