# expect: controllers[1].name: run linear-x-loe would write linear-x-loe.*, which run linear-x writes too
# controller x's fault-estimate figure is linear-x-loe.png, controller x-loe's main figure too (issue 16)
name: lqr_linear_thesis
description: "Thesis \xA74.2.6 reduced-order longitudinal model on the linear plant.\
  \ LQR and LQI hold the airspeed and track a +0.02 rad pitch step at 5 s (a steady\
  \ climb at constant speed)."
duration_s: 60.0
seed: 0
plant_dt_s: 0.01
plants:
- linear
model: reduced_longitudinal
controllers:
- name: x
  type: lqr
  dt_s: 0.05
  loop:
    cvs:
    - airspeed_mps
    - theta_rad
    Q:
    - 1.0
    - 0.0
    - 1000.0
    - 10.0
    R:
    - 10.0
    - 100.0
- name: x-loe
  type: lqr
  dt_s: 0.05
  loop:
    cvs:
    - airspeed_mps
    - theta_rad
    Q:
    - 1.0
    - 0.0
    - 1000.0
    - 10.0
    R:
    - 10.0
    - 100.0
    integral_cvs:
    - airspeed_mps
    - theta_rad
    Q_integral:
    - 0.1
    - 100.0
setpoints:
  airspeed_mps:
  - - 0.0
    - 0.0
  theta_rad:
  - - 0.0
    - 0.0
  - - 5.0
    - 0.02
outputs:
  plots: true
