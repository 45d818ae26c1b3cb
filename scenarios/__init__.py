"""The shipped scenarios, installed as the data package ``flightsim._scenarios``."""
