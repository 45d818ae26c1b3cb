"""Campaigns: many cases of a scenario over key paths, flown on local processes or Dask.

A campaign file (:mod:`flightsim.campaign.spec`) names a base scenario, overrides and axes;
:mod:`~flightsim.campaign.cases` makes each case a validated scenario identified by a content
hash; :mod:`~flightsim.campaign.executors` flies them; :mod:`~flightsim.campaign.store` keeps
the rows; :mod:`~flightsim.campaign.envelope` draws the envelopes. :func:`sweep` does it all.
"""

from __future__ import annotations

from flightsim.campaign.run import SweepStats, sweep
from flightsim.campaign.spec import Campaign, load_campaign

__all__ = ["Campaign", "SweepStats", "load_campaign", "sweep"]
