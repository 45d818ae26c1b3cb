# expect: controllers[0].loop.cvs[1]: 'alt_m' is not a loop state; expected one of airspeed_mps, alpha_rad, theta_rad, q_radps
# an altitude CV on the reduced-order model, which has no altitude state
name: bad
duration_s: 6.0
plants: [linear]
model: reduced_longitudinal
controllers:
  - name: lqr
    type: lqr
    dt_s: 0.05
    loop:
      cvs: [airspeed_mps, alt_m]
      Q: [1.0, 0.0, 1000.0, 10.0]
      R: [10.0, 100.0]
setpoints:
  theta_rad: [[0.0, 0.0], [1.0, 0.02]]
