"""The aircraft folders, installed as the data package ``flightsim._aircraft``."""
