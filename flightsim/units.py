"""Unit conversions used at the JSBSim boundary and for the thesis's imperial models."""

from __future__ import annotations

FT_TO_M = 0.3048
M_TO_FT = 1.0 / FT_TO_M
DEG_TO_RAD = 0.017453292519943295
RAD_TO_DEG = 1.0 / DEG_TO_RAD
G0_MPS2 = 9.80665
