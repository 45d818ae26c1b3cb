"""Compose the project's F-16 from the installed jsbsim package's airframe and our own FCS.

The airframe (metrics, mass balance, ground reactions, propulsion, aerodynamics) is read at load
time from ``aircraft/f16/f16.xml`` inside the installed jsbsim package; the stock fly-by-wire
``<flight_control>``, its systems, external reactions and outputs are dropped, and the project's
``aircraft/f16/fcs.xml`` is inserted. The composed model is written to a cache folder outside the
source tree, keyed by a hash of both inputs, and reused while neither changes.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

from flightsim.errors import FlightsimError
from flightsim.resources import aircraft_dir, cache_dir

#: Name of the composed model (folder and file stem JSBSim loads).
MODEL_NAME = "flightsim_f16"

#: Airframe sections taken from the stock model, in JSBSim's expected order.
_AIRFRAME_SECTIONS = ("metrics", "mass_balance", "ground_reactions", "propulsion")


def _stock_model(jsbsim_root: Path) -> Path:
    path = jsbsim_root / "aircraft" / "f16" / "f16.xml"
    if not path.is_file():
        raise FlightsimError(f"the installed jsbsim package has no F-16 model at {path}")
    return path


def _fcs_source() -> Path:
    path = aircraft_dir() / "f16" / "fcs.xml"
    if not path.is_file():
        raise FlightsimError(f"the project's flight control system is missing: {path}")
    return path


def _compose_xml(stock: Path, fcs: Path) -> bytes:
    """Return the composed fdm_config document as bytes."""
    stock_root = ET.parse(stock).getroot()
    fcs_root = ET.parse(fcs).getroot()
    config = ET.Element("fdm_config", {
        "name": "F-16 airframe (jsbsim package) with the flightsim direct-surface FCS",
        "version": stock_root.get("version", "2.0"),
        "release": "BETA",
    })
    header = ET.SubElement(config, "fileheader")
    ET.SubElement(header, "author").text = "flightsim (composed from the jsbsim package's f16.xml)"
    ET.SubElement(header, "description").text = (
        "Airframe of JSBSim's General Dynamics F-16A; flight control system of flightsim."
    )
    for tag in _AIRFRAME_SECTIONS:
        section = stock_root.find(tag)
        if section is None:
            raise FlightsimError(f"{stock}: the stock F-16 has no <{tag}> section")
        config.append(section)
    config.append(fcs_root)
    aero = stock_root.find("aerodynamics")
    if aero is None:
        raise FlightsimError(f"{stock}: the stock F-16 has no <aerodynamics> section")
    config.append(aero)
    ET.indent(config)
    body: bytes = ET.tostring(config, encoding="utf-8", xml_declaration=True)
    return body


def composed_aircraft_dir(jsbsim_root: Path) -> Path:
    """Compose the model if needed and return the folder to pass to ``set_aircraft_path``.

    Parameters
    ----------
    jsbsim_root
        The installed jsbsim package's data folder (``jsbsim.get_default_root_dir()``).

    Returns
    -------
    Path
        A cache folder holding ``flightsim_f16/flightsim_f16.xml``.
    """
    stock, fcs = _stock_model(jsbsim_root), _fcs_source()
    digest = hashlib.sha256(stock.read_bytes() + b"\0" + fcs.read_bytes()).hexdigest()[:16]
    folder = cache_dir() / f"aircraft-{digest}"
    target = folder / MODEL_NAME / f"{MODEL_NAME}.xml"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(_compose_xml(stock, fcs))
        os.replace(tmp, target)  # atomic: a concurrent loader never sees half a file
    return folder
