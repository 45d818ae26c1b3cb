"""The scenario's fixed vocabularies: plant kinds and loop names."""

from __future__ import annotations

from enum import StrEnum


class PlantKind(StrEnum):
    """Which plant a run flies on."""

    JSBSIM = "jsbsim"
    LINEAR = "linear"


class LoopName(StrEnum):
    """A control loop: the aircraft's two decoupled loops, or the one loop of a library model."""

    LONGITUDINAL = "longitudinal"
    LATERAL = "lateral"
    LOOP = "loop"
