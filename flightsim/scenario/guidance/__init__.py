"""Guidance laws: one module per law, each registered in ``GUIDANCE``.

The scenario's ``guidance`` block picks one with ``law`` (default ``algorithm2``). A law
registers ``parse(block, at, plant_dt_s, duration_s)``, ``dump(spec)`` and
``build(spec, signal_names, signals0, trim) -> flightsim.sim.guided.GuidedSetpoints`` (its
waypoints placed at the aircraft's start ``signals0``); traits ``commands`` (the CVs it
commands, deviations from trim), ``keys`` (its YAML keys besides ``law``) and ``signals`` (the
plant signals it reads).
"""
