# The fault-tolerance envelope of the main job (issue 15): the helix of helix_faults.yaml on the
# JSBSim F-16, both controllers (efficient MPC with eq. 58 reconfiguration, integral-action MPC,
# each with its observer bank), with the elevator, the aileron or both losing 10 … 90 % of
# their effectiveness at one of three times: 60 s (in the climb), 97.5 s (the main job's T/2,
# the top of the climb) and 135 s (in the descent). 3 × 9 × 3 = 81 cases, 162 runs.
# Success: completed with path RMS ≤ 150 m and altitude error ≤ 100 m (the main job's target).
# Run: python -m flightsim sweep fault_envelope --workers 2   (docs/results.md, "Campaigns")
name: fault_envelope
description: >-
  Elevator, aileron or both at LOE -0.1 … -0.9 at 60, 97.5 or 135 s, on the main job's helix
  on JSBSim, efficient and integral-action MPC.
base: ../helix_faults.yaml
set:
  plants: [jsbsim]
axes:
  - key: faults                      # which surfaces fail (the list replaces the base's faults)
    values:
      - [{surface: elevator, t_s: 97.5, loe: -0.5}]
      - [{surface: aileron, t_s: 97.5, loe: -0.5}]
      - [{surface: elevator, t_s: 97.5, loe: -0.5}, {surface: aileron, t_s: 97.5, loe: -0.5}]
    labels: [elevator, aileron, both]
  - {key: "faults[*].loe", linspace: [-0.1, -0.9, 9]}
  - {key: "faults[*].t_s", values: [60.0, 97.5, 135.0]}
mode: cross
keep: summary
success: {path_rms_m: 150.0, altitude_max_m: 100.0}
plots:
  - ["faults[*].loe", faults]
  - ["faults[*].loe", "faults[*].t_s"]
