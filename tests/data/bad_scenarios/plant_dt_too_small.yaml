# expect: plant_dt_s: duration_s / plant_dt_s is 6e+10 plant steps; at most 5e+06
# a plant step so small that the run could not be recorded
name: bad
duration_s: 6.0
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
plant_dt_s: 1.0e-10
