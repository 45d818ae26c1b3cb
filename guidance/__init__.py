"""Guidance laws and reference trajectories (plain numpy; no flightsim, no jsbsim)."""
