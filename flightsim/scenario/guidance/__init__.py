"""Guidance laws: one module per law, each registered in ``GUIDANCE``.

The scenario's ``guidance`` block picks one with ``law`` (default ``algorithm2``). A law
registers ``parse(block, at, plant_dt_s, duration_s)``, ``dump(spec)`` and
``build(spec, signal_names, signals0, trim) -> flightsim.sim.guided.GuidedSetpoints`` (its
waypoints placed at the aircraft's start ``signals0``); traits ``commands`` (the CVs it
commands, deviations from trim), ``keys`` (its YAML keys besides ``law``) and ``signals`` (the
plant signals it reads); optionally ``resolve(spec, at, trim) -> spec``, called by the loader
with the runs' trim (``_feasibility.TrimContext``) to fill in what depends on it
(``radius_m: auto``) and to refuse a reference that cannot be flown from it (a turn the bank
limit cannot hold), and ``record(spec, trim) -> dict``, summary.json's ``guidance`` entry.
Shared checks are in ``_feasibility.py``.
"""
