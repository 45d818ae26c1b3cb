"""Sensor models: one module per kind, each registered in ``SENSORS``.

The scenario's ``noise`` block picks one with ``type`` (default ``white``). A kind registers
``parse(block, at, signals)``, ``dump(spec)`` and ``build(spec, signal_names, seed) ->
flightsim.sim.sensors.Sensors``; traits ``keys`` (its YAML keys besides ``type``).
"""
