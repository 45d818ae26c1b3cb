# Thesis §3.4 and chapter 6: the observer bank (moving-window FFT) against the two-stage Kalman
# filter, which the thesis calls better for stochastic systems but did not fly under noise. The
# §5.2 flight (generic longitudinal model, Table 5.8 faults) with white measurement noise on
# every output at four levels (σ = the level × 0.01 m/s, 0.01 m/s, 1e-4 rad/s, 1e-4 rad, 0.01 m
# on u, w, q, θ, z), five seeds each. The TSKF is told the noise (its R = σ², zipped with the
# level; 1e-8 without noise, the scenario's value); the banks keep the thesis's tuning (they
# have no noise model). Every controller of thesis_generic_faults flies.
# Run: python -m flightsim sweep thesis_bank_vs_tskf --workers 2, then
#      python benchmarks/thesis_claims.py bank-vs-tskf   (docs/thesis-claims.md)
name: thesis_bank_vs_tskf
base: ../thesis_generic_faults.yaml
set: {seed: null, seeds: [1, 2, 3, 4, 5]}
axes:
  - key: noise
    values:
      - {measurement_std: {}}
      - {measurement_std: {u_mps: 0.01, w_mps: 0.01, q_radps: 1.0e-4, theta_rad: 1.0e-4, z_down_m: 0.01}}
      - {measurement_std: {u_mps: 0.05, w_mps: 0.05, q_radps: 5.0e-4, theta_rad: 5.0e-4, z_down_m: 0.05}}
      - {measurement_std: {u_mps: 0.2, w_mps: 0.2, q_radps: 2.0e-3, theta_rad: 2.0e-3, z_down_m: 0.2}}
    labels: [0, 1, 5, 20]
  - key: "controllers[4].loop.estimator.R"
    values:
      - [1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8, 1.0e-8]
      - [1.0e-4, 1.0e-4, 1.0e-8, 1.0e-8, 1.0e-4]
      - [2.5e-3, 2.5e-3, 2.5e-7, 2.5e-7, 2.5e-3]
      - [4.0e-2, 4.0e-2, 4.0e-6, 4.0e-6, 4.0e-2]
    labels: [1e-8, "σ² (1)", "σ² (5)", "σ² (20)"]
mode: zip
success: {path_rms_m: null, altitude_max_m: null}
