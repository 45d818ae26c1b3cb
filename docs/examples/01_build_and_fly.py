"""Example: build a scenario in Python (no YAML), fly it on the linear and JSBSim plants."""

# %% [markdown]
# # Build a scenario in Python and fly it on both plants
#
# No YAML file: `flightsim.Scenario.build` takes the scenario's keys (docs/scenarios.md) as
# keyword arguments. The F-16 is trimmed at 3048 m / 152.4 m/s; an LQR holds airspeed and
# altitude and steps the altitude by +20 m at 5 s (the controller of
# scenarios/lqr_altitude_step.yaml, flown 20 s instead of 90 s). `flightsim.simulate` flies it
# on JSBSim's nonlinear F-16 and on its linearisation, in memory; the two altitude responses
# are compared, and figures are drawn and one saved.
#
# Run: `python docs/examples/01_build_and_fly.py [OUTPUT_FOLDER]`. The figure goes to
# OUTPUT_FOLDER, else to `$FLIGHTSIM_EXAMPLES_OUT`, else to a new temporary folder; nothing is
# written into the current folder.

# %%
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import flightsim
import flightsim.plots

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
elif os.environ.get("FLIGHTSIM_EXAMPLES_OUT"):
    out = Path(os.environ["FLIGHTSIM_EXAMPLES_OUT"])
else:
    out = Path(tempfile.mkdtemp(prefix="flightsim-example-"))
print(f"output folder: {out}")

# %% [markdown]
# ## The scenario
#
# Components are plain dicts and lists, exactly as in a YAML file. The LQR weights are per
# model state (longitudinal: airspeed_mps, alpha_rad, theta_rad, q_radps, alt_m; lateral:
# beta_rad, phi_rad, p_radps, r_radps, psi_rad) and per input (throttle, elevator; aileron,
# rudder). Setpoints are deviations from trim.

# %%
scenario = flightsim.Scenario.build(
    name="altitude_step_20s",
    description="LQR altitude step of 20 m at 5 s, F-16 on JSBSim and on its linearisation",
    duration_s=20.0,
    plants=["linear", "jsbsim"],
    aircraft={"type": "f16", "trim": {"altitude_m": 3048.0, "airspeed_mps": 152.4}},
    controllers=[{
        "name": "lqr",
        "type": "lqr",
        "dt_s": 0.02,
        "longitudinal": {
            "cvs": ["airspeed_mps", "alt_m"],
            "Q": [1.0, 0.0, 100.0, 400.0, 0.01],
            "R": [100.0, 900.0],
            "integral_cvs": ["airspeed_mps"],
            "Q_integral": [0.05],
        },
        "lateral": {
            "cvs": ["beta_rad", "phi_rad"],
            "Q": [1000.0, 400.0, 10.0, 10.0, 1.0],
            "R": [400.0, 400.0],
            "integral_cvs": ["beta_rad"],
            "Q_integral": [10.0],
        },
    }],
    setpoints={"alt_m": [[0.0, 0.0], [5.0, 20.0]]},
)
print("runs:", ", ".join(scenario.run_names))

# %% [markdown]
# ## Fly it on both plants
#
# Each `simulate` call trims and linearises the F-16, builds the LQR on the linearisation and
# flies one run; it returns a `Flight`.

# %%
flights = {plant: flightsim.simulate(scenario, plant=plant) for plant in ("linear", "jsbsim")}
for flight in flights.values():
    print(f"{flight.run.name}: {flight.status.value}, {flight.t_s.size} samples, "
          f"final altitude {flight['alt_m'][-1]:.2f} {flight.units['alt_m']}, "
          f"{flight.summary.real_time_factor:.0f}x real time")

# %% [markdown]
# ## Linear against JSBSim
#
# Both plants are sampled at the same plant steps, so the altitudes compare sample by sample.

# %%
linear, jsbsim = flights["linear"], flights["jsbsim"]
assert np.array_equal(linear.t_s, jsbsim.t_s)
diff = np.abs(linear["alt_m"] - jsbsim["alt_m"])
k = int(np.argmax(diff))
print(f"largest altitude difference linear vs JSBSim: {diff[k]:.3f} m at t = {linear.t_s[k]:.2f} s")
for flight in flights.values():
    step = flight.summary.step_response["alt_m"][0]
    print(f"{flight.run.name}: +20 m step at {step.t_step_s:g} s, overshoot "
          f"{step.overshoot_pct:.2f} %, 2 % settling {step.settling_time_s:.2f} s, "
          f"final error {step.steady_state_error:+.3f} m")

# %% [markdown]
# ## The time history as a DataFrame
#
# The columns are those of the run's CSV (`t_s` first); `df.attrs["units"]` holds each unit.

# %%
df = jsbsim.to_pandas()
print(df[["t_s", "alt_m", "sp_alt_m", "airspeed_mps", "u_elevator"]].iloc[::400].to_string())
print("units:", {c: df.attrs["units"][c] for c in ("t_s", "alt_m", "airspeed_mps", "u_throttle")})

csv_path = jsbsim.to_csv(out / f"{jsbsim.run.name}.csv")
header = csv_path.read_text(encoding="utf-8").splitlines()[0]
print(f"wrote {csv_path} ({len(header.split(','))} columns)")

# %% [markdown]
# ## Figures
#
# `flight.plot(kind)` returns a matplotlib Figure (in a notebook, make it a cell's result to
# see it); `flightsim.plots.save_figure` writes one (PNG, PDF or SVG from the suffix).

# %%
print("figure kinds:", ", ".join(flightsim.plots.KINDS))
overview = jsbsim.plot()                 # CVs against setpoints, inputs against limits
cvs = linear.plot("cvs", cvs=["alt_m", "airspeed_mps"], title="linear plant: altitude step")
altitude = jsbsim.plot("altitude")
saved = flightsim.plots.save_figure(overview, out / "jsbsim-lqr.png")
print(f"saved {saved} ({saved.stat().st_size} bytes)")

# %% [markdown]
# ## What this example claims

# %%
assert all(f.success and f.message == "" for f in flights.values())
assert diff.max() < 0.5                                      # the plants agree within 0.5 m
for flight in flights.values():
    assert abs(flight["alt_m"][-1] - 3068.0) < 0.5           # trim 3048 m + the 20 m step
assert list(df.columns) == header.split(",") and header.startswith("t_s,")
assert df.attrs["units"]["alt_m"] == "m" and df.attrs["units"]["t_s"] == "s"
for fig in (overview, cvs, altitude):
    assert isinstance(fig, Figure) and len(fig.axes) > 0
assert len(cvs.axes) == 2
assert saved.is_file() and saved.parent == out
print("ok")
