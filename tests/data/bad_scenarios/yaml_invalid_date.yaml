# expect: YAML error at line 4, column 13: cannot read the value '2024-13-45': month must be in 1..12
# an unquoted value that YAML reads as a date, and no date has month 13
name: bad
duration_s: 2024-13-45
plants: [linear]
model: reduced_longitudinal
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, theta_rad]
      Q: [1.0, 0.0, 1000.0, 10.0]
      R: [10.0, 100.0]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
