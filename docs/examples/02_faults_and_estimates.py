"""Example: an efficient MPC with observer banks under an elevator loss of effectiveness."""

# %% [markdown]
# # A loss of effectiveness and its estimate
#
# The efficient MPC of scenarios/helix_faults.yaml (eq. 58 reconfiguration, an observer bank
# per loop estimating each actuator's loss of effectiveness, LOE) flies a short pitch-attitude
# schedule instead of the helix guidance, and the elevator loses half its effectiveness at 5 s.
# The run's summary (`flight.summary.fault_estimation`) says how fast the estimate found the
# fault; the time history shows it sample by sample, and `flight.plot("loe")` draws it.
#
# Run: `python docs/examples/02_faults_and_estimates.py [OUTPUT_FOLDER]` (default
# `$FLIGHTSIM_EXAMPLES_OUT`, else a new temporary folder) for the saved figure.

# %%
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import flightsim
import flightsim.plots
from flightsim.resources import scenarios_dir

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
elif os.environ.get("FLIGHTSIM_EXAMPLES_OUT"):
    out = Path(os.environ["FLIGHTSIM_EXAMPLES_OUT"])
else:
    out = Path(tempfile.mkdtemp(prefix="flightsim-example-"))

# %% [markdown]
# ## The controller of helix_faults.yaml, with setpoints instead of guidance
#
# `to_dict()` gives the shipped scenario as its YAML keys (defaults filled in); its first
# controller, `empc`, is reused as it is. Its banks take the absolute deflection (trim
# included) as the LOE signal, so the linear plant is told to apply the LOE the same way
# (`linear_plant.loe_applies_to: absolute`), as in the helix scenario.

# %%
helix = flightsim.load_scenario(scenarios_dir() / "helix_faults.yaml").to_dict()
empc = helix["controllers"][0]
bank = empc["longitudinal"]["estimator"]
print(f"controller {empc['name']} ({empc['type']}, dT {empc['dt_s']} s), longitudinal "
      f"estimator {bank['type']}: epsilon {bank['epsilon']}, M_v {bank['ma_length']}, "
      f"M_v2 {bank['fft_length']}, reconfiguration {empc['longitudinal']['reconfiguration']}")

FAULT_S, LOE = 5.0, -0.5
scenario = flightsim.Scenario.build(
    name="empc_elevator_loe",
    duration_s=16.0,
    plants=["jsbsim", "linear"],
    aircraft=helix["aircraft"],
    linear_plant={"loe_applies_to": "absolute"},
    controllers=[empc],
    limits=helix["limits"],
    setpoints={"theta_rad": [[2.0, 0.02], [10.0, 0.0]]},   # +0.02 rad pitch from 2 s to 10 s
    faults=[{"t_s": FAULT_S, "surface": "elevator", "loe": LOE}],
    outputs={"settle_s": 5.0},                              # fault_estimate_error from 10 s
)

# %% [markdown]
# ## Fly it
#
# The first MPC flight of a fresh environment compiles the numba kernels (some seconds, once:
# they are cached).

# %%
flights = {plant: flightsim.simulate(scenario, plant=plant) for plant in ("jsbsim", "linear")}
for flight in flights.values():
    print(f"{flight.run.name}: {flight.status.value}, {flight.summary.qp.solves} QP solves, "
          f"{flight.summary.qp.fallbacks} fallbacks")

# %% [markdown]
# ## The estimate in the summary and in the time history
#
# `fault_estimation[surface].steps` has one entry per change of the true LOE: the detection
# delay (|f̂ − f_before| beyond half the step), the settling time (into ±0.05 of the truth for
# the rest of the segment) and the final error. From the history: the time after the fault
# from which |f̂ − f| stays within 0.1.


# %%
def within(flight: flightsim.Flight, surface: str, tol: float, after_s: float) -> float | None:
    """Return the time after ``after_s`` from which |f̂ − f| stays within ``tol`` (or None)."""
    t = flight.t_s
    error = np.abs(flight[f"loe_est_{surface}"] - flight[f"loe_true_{surface}"])
    outside = np.flatnonzero((t >= after_s) & (error > tol))
    if outside.size == 0:
        return 0.0
    if outside[-1] + 1 >= t.size:
        return None
    return float(t[outside[-1] + 1] - after_s)


results = {}
for flight in flights.values():
    est = flight.summary.fault_estimation
    step = est["elevator"].steps[0]
    within_01 = within(flight, "elevator", 0.1, FAULT_S)
    results[flight.run.name] = (step, within_01)
    print(f"{flight.run.name}: elevator LOE {step.true_loe:+.2f} at {step.t_s:g} s; detected "
          f"after {step.detection_delay_s:.2f} s, within ±0.05 after {step.settling_time_s:.2f} s, "
          f"within ±0.1 after {within_01:.2f} s; final estimate "
          f"{flight['loe_est_elevator'][-1]:+.4f}; largest |f̂ − f| once settled "
          f"{flight.summary.fault_estimate_error.max:.4f}")
    print("    false alarms:", {s: f.false_alarm for s, f in est.items()})

# %% [markdown]
# ## Figures: the LOE estimate against the truth, and the filtered inputs behind it

# %%
jsbsim = flights["jsbsim"]
loe = jsbsim.plot("loe")
filtered = jsbsim.plot("filtered-inputs")
saved = flightsim.plots.save_figure(loe, out / "jsbsim-empc-loe.png")
print(f"saved {saved}")

# %% [markdown]
# ## What this example claims

# %%
for flight in flights.values():
    assert flight.success, flight.message
    step, within_01 = results[flight.run.name]
    assert step.t_s == FAULT_S and step.true_loe == LOE
    assert within_01 is not None and within_01 <= 3.0      # within 0.1 of the truth in 3 s
    assert step.settling_time_s is not None and step.settling_time_s <= 3.0
    assert abs(flight["loe_est_elevator"][-1] - LOE) < 0.05
    est = flight.summary.fault_estimation
    assert not any(f.false_alarm for f in est.values())   # no healthy surface flagged
    assert flight.summary.fault_estimate_error.faulted == ("elevator",)
    assert flight.summary.qp.fallbacks == 0
assert len(loe.axes) > 0 and len(filtered.axes) > 0 and saved.is_file()
print("ok")
