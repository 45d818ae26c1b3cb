"""FlightGear: the live stream of ``run --flightgear`` and ``replay``, received on a real socket.

A UDP socket on 127.0.0.1 (an ephemeral port) receives what a short flight on both plants
streams: JSBSim's own FGNetFDM packets for the JSBSim run, flightsim's for the linear run. Each
packet is decoded and checked against the run's CSV at the packet's time: the packets carry the
simulated time in ms in ``cur_time`` (JSBSim's ``<time type="simulation">``, flightsim's own the
same), and the CSV has a row every 10 ms, so the row is ``round(cur_time / 10)``. The JSBSim
packets check the decoder (JSBSim encoded them) and the geodesy (JSBSim computed their latitude
and longitude); the replayed and linear-run packets then check flightsim's encoder against the
CSV through that decoder.
"""

from __future__ import annotations

import dataclasses
import math
import socket
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from flightsim import cli
from flightsim.flightgear.fdm import FDM_VERSION, FIELDS, PACKET_SIZE, FdmPacket, decode, encode
from flightsim.flightgear.frames import calibrated_airspeed_kt
from flightsim.flightgear.geodesy import geodetic_to_local, local_to_geodetic
from flightsim.flightgear.live import Endpoint, Live
from flightsim.flightgear.replay import replay
from flightsim.plants.jsbsim import START_LAT_RAD, START_LON_RAD
from flightsim.results.csv import read_history_csv
from flightsim.sim.history import TimeHistory
from flightsim.sim.realtime import RealTimePacer

SCENARIO = Path(__file__).parent / "data" / "flightgear_short.yaml"
FT_TO_M = 0.3048
ROW_MS = 10.0  # the scenario's plant_dt_s, in ms: one CSV row per 10 ms
EARTH_M = 6.371e6  # for turning small latitude/longitude differences into metres


def _listener() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    sock.bind(("127.0.0.1", 0))
    return sock


def _received(sock: socket.socket) -> list[bytes]:
    """Return every datagram waiting on ``sock`` (quiet for half a second: all are in)."""
    sock.settimeout(0.5)
    out = []
    try:
        while True:
            out.append(sock.recv(65536))
    except TimeoutError:
        return out


def _streams(packets: list[FdmPacket]) -> list[list[FdmPacket]]:
    """Split the packets into runs: each run's ``cur_time`` starts again near 0."""
    runs: list[list[FdmPacket]] = []
    for p in packets:
        if not runs or p.cur_time < runs[-1][-1].cur_time:
            runs.append([])
        runs[-1].append(p)
    return runs


@pytest.fixture(scope="module")
def streamed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, list]]:
    """Fly the short scenario with --flightgear to a local socket; its folder and its runs."""
    out = tmp_path_factory.mktemp("fg")
    sock = _listener()
    port = sock.getsockname()[1]
    try:
        status = cli.main(["run", str(SCENARIO), "--out", str(out / "runs"), "--no-plots",
                           "--flightgear", f"127.0.0.1:{port}"])
        assert status == 0
        datagrams = _received(sock)
    finally:
        sock.close()
    assert {len(d) for d in datagrams} == {PACKET_SIZE}
    yield out / "runs" / "flightgear_short", _streams([decode(d) for d in datagrams])


def _check_against_csv(packets: list[FdmPacket], history: TimeHistory) -> np.ndarray:
    """Check each packet against the CSV row at its time; return the rows."""
    rows = np.array([round(p.cur_time / ROW_MS) for p in packets])
    assert all(p.version == FDM_VERSION for p in packets)

    def col(name: str) -> np.ndarray:
        return history[name][rows]

    def got(name: str) -> np.ndarray:
        return np.array([getattr(p, name) for p in packets])

    north, east, alt = geodetic_to_local(got("latitude_rad"), got("longitude_rad"),
                                         got("altitude_m"), START_LAT_RAD, START_LON_RAD)
    assert np.max(np.hypot(north - col("north_m"), east - col("east_m"))) < 1.0
    assert np.max(np.abs(alt - col("alt_m"))) < 1.0
    for name in ("phi_rad", "theta_rad"):
        np.testing.assert_allclose(got(name), col(name), rtol=0, atol=1e-3, err_msg=name)
    dpsi = np.angle(np.exp(1j * (got("psi_rad") - col("psi_rad"))))  # JSBSim sends 0..2π
    assert np.max(np.abs(dpsi)) < 1e-3
    speed_mps = np.sqrt(got("v_body_u_fps") ** 2 + got("v_body_v_fps") ** 2
                        + got("v_body_w_fps") ** 2) * FT_TO_M  # still air: the airspeed
    np.testing.assert_allclose(speed_mps, col("airspeed_mps"), rtol=0, atol=1e-3)
    np.testing.assert_allclose(got("vcas_kt"), calibrated_airspeed_kt(col("airspeed_mps"),
                                                                      col("alt_m")),
                               rtol=0, atol=1e-3)  # ISA as JSBSim's: 2e-4 kt apart
    assert np.max(np.abs(col("phi_rad"))) > 0.4  # the flight banks: the checks see motion
    return rows


def test_jsbsim_run_streams_jsbsims_own_packets_matching_its_csv(streamed):
    folder, runs = streamed
    assert len(runs) == 2  # the JSBSim run, then the linear run: one after another
    history = read_history_csv(folder / "jsbsim-impc.csv")
    rows = _check_against_csv(runs[0], history)
    # 30 Hz at dt 0.01 s: JSBSim sends every round(1 / 0.3) = 3 frames, over the whole flight
    assert set(np.diff(rows)) == {3} and rows[-1] >= history.t_s.size - 4
    # flightsim's geodesy gives JSBSim's latitude and longitude for the CSV's north/east/alt
    lat, lon, _ = local_to_geodetic(history["north_m"][rows], history["east_m"][rows],
                                    history["alt_m"][rows], START_LAT_RAD, START_LON_RAD)
    dlat = lat - np.array([p.latitude_rad for p in runs[0]])
    dlon = lon - np.array([p.longitude_rad for p in runs[0]])
    assert np.max(np.hypot(dlat, dlon * math.cos(START_LAT_RAD))) * EARTH_M < 1.0


def test_linear_run_streams_flightsims_packets_matching_its_csv(streamed):
    folder, runs = streamed
    history = read_history_csv(folder / "linear-impc.csv")
    rows = _check_against_csv(runs[1], history)
    assert rows[0] == 0 and set(np.diff(rows)) == {3} and rows[-1] == history.t_s.size - 1


def test_streaming_leaves_the_flights_unchanged(streamed, tmp_path):
    folder, _ = streamed
    assert cli.main(["run", str(SCENARIO), "--out", str(tmp_path), "--no-plots"]) == 0
    for name in ("jsbsim-impc.csv", "linear-impc.csv"):
        assert (tmp_path / "flightgear_short" / name).read_bytes() == \
            (folder / name).read_bytes(), name


def test_replay_of_a_linear_run_matches_its_csv(streamed):
    folder, _ = streamed
    sock = _listener()
    try:
        status = cli.main(["replay", str(folder / "linear-impc.csv"), "--flightgear",
                           f"127.0.0.1:{sock.getsockname()[1]}", "--speed", "1000",
                           "--rate", "25"])
        packets = [decode(d) for d in _received(sock)]
    finally:
        sock.close()
    assert status == 0
    history = read_history_csv(folder / "linear-impc.csv")
    rows = _check_against_csv(packets, history)
    assert rows.tolist() == list(range(0, history.t_s.size, 4))  # 25 Hz: every 40 ms row
    elevator = np.array([p.elevator_norm for p in packets]) * 0.4363  # its full deflection
    np.testing.assert_allclose(elevator, history["pos_elevator"][rows], rtol=0, atol=1e-6)


def test_replay_paces_packets_to_the_runs_time(streamed):
    folder, _ = streamed
    clock = _FakeClock()
    sock = _listener()
    try:
        stats = replay(folder / "linear-impc.csv", Endpoint("127.0.0.1", sock.getsockname()[1]),
                       speed=2.0, rate_hz=10.0, clock=clock.now, sleep=clock.sleep)
        sent = len(_received(sock))
    finally:
        sock.close()
    assert stats.packets == sent == 31  # 0, 0.1, ..., 3.0 s
    # every packet after the first waited 0.1 s of the run / speed 2 = 0.05 s of wall time
    np.testing.assert_allclose(clock.sleeps, [0.05] * 30, rtol=0, atol=1e-12)


class _FakeClock:
    """A wall clock that only sleeping advances (and ``late`` to simulate slow work)."""

    def __init__(self) -> None:
        self.t = 100.0
        self.sleeps: list[float] = []

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.t += seconds


def test_pacer_waits_for_the_simulated_time_and_catches_up_when_late():
    clock = _FakeClock()
    pace = RealTimePacer(2.0, clock=clock.now, sleep=clock.sleep)
    pace(1.0)  # the first call starts the clock (simulated 1 s = now)
    pace(1.5)
    assert clock.sleeps == [0.25]
    clock.t += 1.0  # a step took a wall second: 2 simulated seconds behind
    pace(2.0)
    pace(3.0)
    assert clock.sleeps == [0.25]  # late: no waiting until the schedule is caught up
    pace(4.0)
    assert clock.sleeps == pytest.approx([0.25, 0.25])
    with pytest.raises(ValueError, match="speed"):
        RealTimePacer(0.0)


def test_realtime_flight_is_the_same_flight():
    import flightsim

    scenario = dataclasses.replace(flightsim.load_scenario(SCENARIO), duration_s=0.6)
    paced = flightsim.simulate(scenario, plant="linear", live=Live(realtime=True))
    plain = flightsim.simulate(scenario, plant="linear")
    assert paced.success and paced.t_s[-1] == pytest.approx(0.6)
    np.testing.assert_array_equal(paced.history.data, plain.history.data)


def test_packet_table_matches_the_dataclass_and_round_trips():
    assert [f.name for f in dataclasses.fields(FdmPacket)] == [name for name, _, _ in FIELDS]
    assert PACKET_SIZE == 408  # sizeof(FGNetFDM) of net_fdm.hxx version 24
    packet = FdmPacket(latitude_rad=0.7, longitude_rad=-1.2, altitude_m=3048.25, phi_rad=0.5,
                       rpm=(1.0, 2.0, 3.0, 4.0), wow=(1, 0, 1), cur_time=1234, warp_s=-3)
    data = encode(packet)
    assert data[:4] == b"\x00\x00\x00\x18"  # version 24, big-endian
    assert decode(data) == packet
    with pytest.raises(ValueError, match="408 bytes"):
        decode(data[:-1])
    with pytest.raises(ValueError, match="version 25"):
        decode(b"\x00\x00\x00\x19" + data[4:])


def test_local_and_geodetic_positions_round_trip():
    north = np.array([0.0, 1500.0, -16000.0, 40000.0])
    east = np.array([0.0, -300.0, 8000.0, -25000.0])
    alt = np.array([3048.0, 10.0, 9000.0, 500.0])
    lat, lon, h = local_to_geodetic(north, east, alt, START_LAT_RAD, START_LON_RAD)
    back = geodetic_to_local(lat, lon, h, START_LAT_RAD, START_LON_RAD)
    np.testing.assert_allclose(np.array(back), [north, east, alt], rtol=0, atol=1e-6)
    assert lat[0] == pytest.approx(START_LAT_RAD, abs=1e-15)
    assert lat[1] > START_LAT_RAD and lon[1] < START_LON_RAD  # north and west of the start


@pytest.mark.parametrize("argv", [
    ["--flightgear", "127.0.0.1"], ["--flightgear", ":5500"], ["--flightgear", "127.0.0.1:0"],
    ["--flightgear", "127.0.0.1:70000"], ["--flightgear", "127.0.0.1:abc"],
    ["--flightgear", "no-such-host.invalid:5500"],
    ["--flightgear", "127.0.0.1:5500", "--fg-rate", "0"],
    ["--flightgear", "127.0.0.1:5500", "--fg-rate", "fast"], ["--fg-rate", "10"],
    ["--realtime", "--jobs", "2"],
], ids=["no-port", "no-host", "port-0", "port-too-big", "port-not-a-number", "unknown-host",
        "rate-0", "rate-not-a-number", "rate-without-stream", "realtime-with-jobs"])
def test_bad_live_options_exit_2_with_one_line(argv, tmp_path, capsys):
    assert cli.main(["run", "lqr_linear_thesis", "--out", str(tmp_path / "runs"), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert not (tmp_path / "runs").exists()  # nothing written


def test_replay_refuses_a_file_that_is_not_a_run_with_one_line(tmp_path, capsys):
    no_position = tmp_path / "thesis.csv"
    no_position.write_text("t_s,u_mps,alpha_rad\n0,1,2\n0.01,1,2\n")
    cases = {no_position: "no north_m, east_m, alt_m, phi_rad",
             tmp_path / "missing.csv": "No such file",
             SCENARIO: "not a flightsim run CSV"}
    for path, message in cases.items():
        assert cli.main(["replay", str(path), "--flightgear", "127.0.0.1:5500"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and err.count("\n") == 1, err
    assert cli.main(["replay", str(no_position), "--flightgear", "127.0.0.1"]) == 2
    assert "expected HOST:PORT" in capsys.readouterr().err
