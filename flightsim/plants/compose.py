"""Compose the project's aircraft from the installed jsbsim package's airframe and our own FCS.

The airframe (metrics, mass balance, ground reactions, propulsion, aerodynamics) is read at load
time from ``aircraft/<airframe>/<airframe>.xml`` inside the installed jsbsim package; the stock
``<flight_control>``, its systems, external reactions and outputs are dropped, and the project's
``<flight_control>``, generated from ``aircraft/<name>/aircraft.yaml`` by
:mod:`flightsim.plants.fcs`, is inserted. The composed model is written to a cache folder outside
the source tree, keyed by a hash of the stock file and the generated FCS, and reused while
neither changes.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

from flightsim.errors import FlightsimError
from flightsim.plants.aircraft import AircraftData, load_aircraft
from flightsim.plants.fcs import FCS_NAME, fcs_bytes, flight_control
from flightsim.resources import cache_dir

#: Airframe sections taken from the stock model, in JSBSim's expected order.
_AIRFRAME_SECTIONS = ("metrics", "mass_balance", "ground_reactions", "propulsion")


def model_name(aircraft: AircraftData) -> str:
    """Return the composed model's name for ``aircraft`` (``flightsim_f16``)."""
    return f"flightsim_{aircraft.key}"


#: Name of the composed F-16 (folder and file stem JSBSim loads).
MODEL_NAME = model_name(load_aircraft("f16"))


def _stock_model(jsbsim_root: Path, aircraft: AircraftData) -> Path:
    path = jsbsim_root / "aircraft" / aircraft.airframe / f"{aircraft.airframe}.xml"
    if not path.is_file():
        raise FlightsimError(f"the installed jsbsim package has no {aircraft.name} model at {path}")
    return path


def _compose_xml(stock: Path, aircraft: AircraftData) -> bytes:
    """Return the composed fdm_config document as bytes."""
    stock_root = ET.parse(stock).getroot()
    config = ET.Element("fdm_config", {
        "name": f"{aircraft.name} airframe (jsbsim package) with the {FCS_NAME}",
        "version": stock_root.get("version", "2.0"),
        "release": "BETA",
    })
    header = ET.SubElement(config, "fileheader")
    ET.SubElement(header, "author").text = (
        f"flightsim (composed from the jsbsim package's {stock.name})"
    )
    ET.SubElement(header, "description").text = (
        f"Airframe of JSBSim's {aircraft.description}; flight control system of flightsim."
    )
    for tag in _AIRFRAME_SECTIONS:
        section = stock_root.find(tag)
        if section is None:
            raise FlightsimError(f"{stock}: the stock {aircraft.name} has no <{tag}> section")
        config.append(section)
    config.append(flight_control(aircraft))
    aero = stock_root.find("aerodynamics")
    if aero is None:
        raise FlightsimError(f"{stock}: the stock {aircraft.name} has no <aerodynamics> section")
    config.append(aero)
    ET.indent(config)
    body: bytes = ET.tostring(config, encoding="utf-8", xml_declaration=True)
    return body


def composed_aircraft_dir(jsbsim_root: Path, aircraft: AircraftData | None = None) -> Path:
    """Compose the model if needed and return the folder to pass to ``set_aircraft_path``.

    Parameters
    ----------
    jsbsim_root
        The installed jsbsim package's data folder (``jsbsim.get_default_root_dir()``).
    aircraft
        The aircraft's data; default the F-16 (``load_aircraft("f16")``).

    Returns
    -------
    Path
        A cache folder holding ``<model>/<model>.xml`` (:func:`model_name`; ``flightsim_f16``).
    """
    aircraft = load_aircraft("f16") if aircraft is None else aircraft
    stock = _stock_model(jsbsim_root, aircraft)
    digest = hashlib.sha256(stock.read_bytes() + b"\0" + fcs_bytes(aircraft)
                            + b"\0" + _header_key(aircraft)).hexdigest()[:16]
    folder = cache_dir() / f"aircraft-{digest}"
    name = model_name(aircraft)
    target = folder / name / f"{name}.xml"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(_compose_xml(stock, aircraft))
        os.replace(tmp, target)  # atomic: a concurrent loader never sees half a file
    return folder


def _header_key(aircraft: AircraftData) -> bytes:
    """Return the other inputs of the composed document (header texts), for the cache key."""
    return f"{aircraft.key}\0{aircraft.name}\0{aircraft.description}".encode()
