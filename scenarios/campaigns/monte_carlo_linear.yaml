# A Monte Carlo campaign on the linear plant (issue 15): 1,000 cases of the main job's helix
# capture with the integral-action MPC and its observer banks, each with a random loss of
# effectiveness of the elevator and of the aileron (uniform −0.9 … −0.1, each its own draw)
# starting at a random time (uniform 21 … 25 s, after the 20 s capture), 30 s flights. The
# draws are seeded (seed: 1): the same file gives the same 1,000 cases. Linear plant only.
# Run: python -m flightsim sweep monte_carlo_linear --workers 2   (docs/results.md, "Campaigns")
name: monte_carlo_linear
description: >-
  1,000 random elevator and aileron losses (LOE and onset) on the linear F-16, integral-action
  MPC with observer banks, the first 30 s of the helix.
base: ../helix_faults.yaml
seed: 1
set:
  plants: [linear]
  duration_s: 30.0
  outputs: {plots: false, settle_s: 3.0}
  # only the integral-action MPC of the main job (the cheaper loop: dT 0.05 s)
  controllers:
    - name: impc
      type: impc
      dt_s: 0.05
      longitudinal:
        decisions: {}
        cvs: [airspeed_mps, theta_rad]
        n_p: 15
        n_c: 1
        Q: [100.0, 900.0]
        R: [1.0, 1.0]
        integrator_states: false
        estimator: {type: observer_bank, feed: measurement, loe_signal: absolute, bins: any,
                    epsilon: [5.0, 2.0], ma_length: 8, fft_length: 32, min_amplitude: 0.001,
                    others: estimated, update_every: 2}
      lateral:
        decisions: {}
        cvs: [beta_rad, phi_rad]
        n_p: 10
        n_c: 1
        Q: [150.0, 150.0]
        R: [1.0, 1.0]
        integrator_states: false
        estimator: {type: observer_bank, feed: measurement, loe_signal: absolute, bins: any,
                    epsilon: [4.0, 5.0], ma_length: 8, fft_length: 32, min_amplitude: 0.001,
                    others: commanded, update_every: 2}
axes:
  - {key: "faults[0].loe", uniform: [-0.9, -0.1], count: 1000}
  - {key: "faults[1].loe", uniform: [-0.9, -0.1], count: 1000}
  - {key: "faults[*].t_s", uniform: [21.0, 25.0], count: 1000}
mode: zip
keep: summary
plots:
  - ["faults[0].loe", "faults[1].loe"]
