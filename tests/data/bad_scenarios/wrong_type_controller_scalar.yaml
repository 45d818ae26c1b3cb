# expect: controllers[0]: expected a mapping, got a string
# a controller given by name only
name: bad
duration_s: 6.0
plants: [linear]
model: reduced_longitudinal
controllers: [lqr]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
