# Thesis §5.2.3: "the integral action could potentially handle faults of a larger magnitude"
# (than the efficient MPC with eq. 58 reconfiguration), and §3.3: the efficient MPC "has a
# greater risk of destabilizing in the presence of faults" without reconfiguration. The §5.2
# flight (generic longitudinal model, linear plant, every controller of thesis_generic_faults)
# with one throttle and one elevator loss at 8.25 s, crossed over their magnitudes.
# Run: python -m flightsim sweep thesis_fault_magnitude --workers 2, then
#      python benchmarks/thesis_claims.py fault-magnitude   (docs/thesis-claims.md)
name: thesis_fault_magnitude
base: ../thesis_generic_faults.yaml
set:
  faults:
    - {t_s: 8.25, surface: throttle, loe: -0.5}
    - {t_s: 8.25, surface: elevator, loe: -0.5}
axes:
  - {key: "faults[0].loe", values: [-0.2, -0.5, -0.8, -0.95]}
  - {key: "faults[1].loe", values: [-0.2, -0.4, -0.6, -0.8, -0.9, -0.95]}
mode: cross
# a setpoint-tracking flight: no path, so success is "completed" alone; the script reads the
# tracking errors from the table
success: {path_rms_m: null, altitude_max_m: null}
