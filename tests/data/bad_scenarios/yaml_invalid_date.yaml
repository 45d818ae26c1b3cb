# expect: duration_s: expected a number in s, got a string '2024-13-45'
# an unquoted date: YAML 1.1 read it as a date (month 13 failed), the core schema as a string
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
