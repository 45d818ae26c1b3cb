"""Example: fly a scenario into a run folder with flightsim.run and read it back."""

# %% [markdown]
# # Fly a scenario into a run folder and read it back
#
# `flightsim.run` does what `flightsim run FILE` does: every plant × controller of the
# scenario is flown into `<out>/<name>/` (summary.json, one CSV per run,
# scenario.resolved.yaml, figures unless `plots=False`), and a `RunSet` comes back.
# `RunSet.load(folder)` reads such a folder later, in another session.
#
# Here: the shipped LQR altitude step, shortened to 12 s, into a temporary folder.
#
# Run: `python docs/examples/03_run_folder.py [OUTPUT_FOLDER]` (default
# `$FLIGHTSIM_EXAMPLES_OUT`, else a new temporary folder); the run folder is made inside it.

# %%
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

import flightsim
from flightsim.resources import scenarios_dir

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
elif os.environ.get("FLIGHTSIM_EXAMPLES_OUT"):
    out = Path(os.environ["FLIGHTSIM_EXAMPLES_OUT"])
else:
    out = Path(tempfile.mkdtemp(prefix="flightsim-example-"))

# %% [markdown]
# ## A small scenario
#
# `replace` returns a validated copy with top-level keys replaced: a new name (the folder's)
# and 12 s instead of 90 s.

# %%
source = scenarios_dir() / "lqr_altitude_step.yaml"
scenario = flightsim.load_scenario(source).replace(name="lqr_step_12s", duration_s=12.0)
print(f"{scenario.name}: {', '.join(scenario.run_names)}, {scenario.duration_s:g} s")

# %% [markdown]
# ## Fly every run into the folder
#
# `jobs=1` flies the runs in this process, one after the other (`jobs=None`: one process per
# core); `force=True` replaces a folder left by an earlier run of this example. It prints the
# command line's progress lines and table.

# %%
runs = flightsim.run(scenario, out=out, jobs=1, plots=False, force=True)
print(f"\nfolder {runs.folder}: {sorted(p.name for p in runs.folder.iterdir())}")
print(f"exit status {runs.exit_status}; runs {runs.names}")

# %% [markdown]
# ## The table of runs, and each run's summary and time history

# %%
table = runs.to_pandas()
print(table[["run", "plant", "controller", "status", "constraint_violations",
             "real_time_factor"]].to_string(index=False))

for summary in runs:                                   # RunSummary objects, summary.json order
    alt = summary.tracking_error["alt_m"]
    print(f"{summary.name}: {summary.status.value}, altitude error RMS {alt.rms:.2f} m, "
          f"final {alt.final:+.3f} m, CSV {summary.timeseries}")

jsbsim = runs[flightsim.RunId("jsbsim", "lqr")]        # by RunId or by name
history = runs.history("jsbsim-lqr")                    # read back from jsbsim-lqr.csv
print(f"jsbsim-lqr.csv: {len(history.columns)} columns, {history.t_s.size} rows, "
      f"altitude at the end {history['alt_m'][-1]:.2f} {history.units['alt_m']}")

# %% [markdown]
# ## Read the folder back
#
# In a later session only the folder is needed: summary.json gives the summaries,
# scenario.resolved.yaml the scenario.

# %%
again = flightsim.RunSet.load(runs.folder)
print(f"loaded {again.folder}: {again.names}, scenario {again.scenario.name}, "
      f"exit status {again.exit_status}")
print(again.to_pandas()[["run", "status"]].to_string(index=False))

# %% [markdown]
# ## What this example claims

# %%
assert runs.exit_status == 0 and again.exit_status == 0
assert runs.names == ("jsbsim-lqr", "linear-lqr") == scenario.run_names
assert runs.folder == out / "lqr_step_12s"
assert {p.name for p in runs.folder.iterdir()} == {  # .flightsim-run: made by flightsim
    ".flightsim-run", "summary.json", "scenario.resolved.yaml", "jsbsim-lqr.csv", "linear-lqr.csv",
    "report.html"}  # the one-page report: the table (plots=False: no figures)
assert list(table["run"]) == list(runs.names) and set(table["status"]) == {"completed"}
assert jsbsim.name == "jsbsim-lqr" and jsbsim.status is flightsim.RunStatus.COMPLETED
header = (runs.folder / "jsbsim-lqr.csv").read_text(encoding="utf-8").splitlines()[0]
assert header.split(",") == list(history.columns) and header.startswith("t_s,")
assert history.units["alt_m"] == "m" and np.isclose(history.t_s[-1], 12.0)
assert again.runs == runs.runs and again.scenario == scenario
assert again.to_pandas().equals(table)
print("ok")
