"""FlightGear: watch a flight live or replay a recorded one (``docs/flightgear.md``).

:mod:`~flightsim.flightgear.fdm` the FGNetFDM packet (version 24) encoded and decoded;
:mod:`~flightsim.flightgear.geodesy` local positions to latitude and longitude;
:mod:`~flightsim.flightgear.frames` a run's signals as packets; :mod:`~flightsim.flightgear.live`
the live stream and real-time pacing of ``flightsim run --flightgear/--realtime``
(:class:`~flightsim.flightgear.live.Live`); :mod:`~flightsim.flightgear.replay`
``flightsim replay``. JSBSim's own FLIGHTGEAR output is set up in
:meth:`flightsim.plants.jsbsim.JSBSimPlant.streaming` (the one jsbsim importer).
"""

from flightsim.flightgear.live import Live

__all__ = ["Live"]
