# expect: setpoints.phi_rad: the heading_loop generates this setpoint
# a phi setpoint while the heading loop generates phi
name: bad
duration_s: 6.0
plants: [linear]
model: f16_lateral
controllers:
  - name: empc
    type: empc
    dt_s: 0.01
    loop:
      cvs: [phi_rad, beta_rad]
      horizons_s: [2.0, 0.15]
      Q: [150.0, 10.0]
      R: [1.0, 1.0]
heading_loop:
  psi_setpoints: [[0.0, 0.0], [1.0, 0.5]]
  k_p: 1.0
setpoints:
  phi_rad: [[0.0, 0.1]]
