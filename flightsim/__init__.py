"""flightsim: MPC with actuator fault diagnosis on JSBSim's F-16 and on its linear models."""

__version__ = "0.1.0"
