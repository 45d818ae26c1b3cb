"""The thesis model library: ERRATA eigenvalues, to_si, ZOH discretisation, malformed files."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from flightsim.errors import ModelError
from flightsim.plants.library import (
    available_models,
    load_model,
    load_model_file,
    model_path,
    to_si,
    trim_altitude_m,
)
from flightsim.plants.models import LinearModel

#: Continuous-time eigenvalues as listed in ERRATA.md (the thesis's §4.2 poles, checked there).
ERRATA_EIGENVALUES: dict[str, list[complex]] = {
    "f16_longitudinal": [-0.892 + 1.297j, -0.892 - 1.297j, -0.0046 + 0.0846j,
                         -0.0046 - 0.0846j, 0.0015, -1.0, -20.2],
    "f16_lateral": [0.0, -0.350 + 2.870j, -0.350 - 2.870j, -0.0114, -2.568, -0.010, -20.2, -20.2],
    "afti_f16_coupled": [-3.223, 0.0047 + 0.0537j, 0.0047 - 0.0537j, 0.964, -0.391 + 2.962j,
                         -0.391 - 2.962j, -0.027, -2.697],
    "generic_longitudinal": [-2.480 + 3.317j, -2.480 - 3.317j, -0.0115 + 0.1585j,
                             -0.0115 - 0.1585j, -0.0007],
    "reduced_longitudinal": [-1.021 + 1.963j, -1.021 - 1.963j, 0.0067 + 0.270j, 0.0067 - 0.270j],
    "reduced_lateral": [-0.365 + 3.011j, -0.365 - 3.011j, -2.544, -0.0106],
}

# ERRATA prints three (sometimes four) significant figures: rounding the third figure is at most
# half a unit, 5e-3 relative, hence rtol. The small poles are printed to a fixed decimal place
# (0.0015, -0.0007, -0.027), whose rounding is an absolute error: the largest seen is 2e-4 on
# -0.027 (2 figures), hence atol = 2.5e-4, which still keeps the sign of every nonzero small pole
# (checked separately below, since stability hinges on it).
EIG_RTOL = 5e-3
EIG_ATOL = 2.5e-4


def _sorted(values: np.ndarray | list[complex]) -> np.ndarray:
    """Sort eigenvalues by real part, then imaginary part (conjugates share the real part)."""
    v = np.asarray(values, dtype=complex)
    return v[np.lexsort((v.imag, v.real))]


def test_library_lists_the_six_thesis_models() -> None:
    assert available_models() == sorted(ERRATA_EIGENVALUES)


@pytest.mark.parametrize("name", sorted(ERRATA_EIGENVALUES))
def test_eigenvalues_match_errata(name: str) -> None:
    model = load_model(name)
    computed, reference = _sorted(model.eigenvalues()), _sorted(ERRATA_EIGENVALUES[name])
    assert computed.shape == reference.shape
    assert_allclose(computed, reference, rtol=EIG_RTOL, atol=EIG_ATOL)
    # Same stability character: as many right-half-plane poles, and the same sign for every
    # real part the reference does not print as zero.
    nonzero = reference.real != 0.0
    assert_allclose(np.sign(computed.real[nonzero]), np.sign(reference.real[nonzero]))


def test_uncorrected_lateral_entry_gives_an_unstable_pole() -> None:
    model = load_model("f16_lateral")
    i, j = model.state_index("beta_rad"), model.state_index("r_radps")
    assert model.A[i, j] == -0.99
    printed = model.A.copy()
    printed[i, j] = +0.99
    eig = np.linalg.eigvals(printed)
    assert_allclose(eig.real.max(), 2.16, atol=5e-3)
    # ...and the corrected model has none: its largest real part is the pure integrator's 0.
    assert_allclose(model.eigenvalues().real.max(), 0.0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(ERRATA_EIGENVALUES))
def test_models_are_well_formed(name: str) -> None:
    model = load_model(name)
    assert model.name == f"thesis_{name}"
    # H only selects outputs (one 1 per row), and every CV name is the output it selects.
    assert_allclose(model.H.sum(axis=1), 1.0, rtol=0, atol=0)
    picked = [model.outputs[int(np.argmax(row))] for row in model.H]
    assert tuple(picked) == model.cvs
    assert model.x0.shape == (model.n_states,) and model.u0.shape == (model.n_inputs,)


def test_f16_longitudinal_output_matrix_uses_one_not_minus_seven() -> None:
    model = load_model("f16_longitudinal")
    assert_allclose(model.C, np.eye(5, 7), rtol=0, atol=0)


def test_trim_altitude() -> None:
    altitude_m = trim_altitude_m("reduced_longitudinal")
    assert altitude_m is not None
    assert_allclose(altitude_m, 3048.0, rtol=1e-12)
    assert trim_altitude_m("generic_longitudinal") is None


# --- to_si ---------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ERRATA_EIGENVALUES))
def test_to_si_preserves_eigenvalues(name: str) -> None:
    model = load_model(name)
    si = to_si(model)
    # A' = T A T^-1 with T diagonal and well conditioned: equal to rounding.
    assert_allclose(_sorted(si.eigenvalues()), _sorted(model.eigenvalues()), rtol=1e-9,
                    atol=1e-12)
    assert not any(s.endswith(("_ft", "_fps")) for s in si.states + si.outputs + si.cvs)


def test_to_si_renames_and_scales_the_operating_point() -> None:
    si = to_si(load_model("reduced_longitudinal"))
    assert si.states == ("airspeed_mps", "alpha_rad", "theta_rad", "q_radps")
    assert si.cvs == ("airspeed_mps", "theta_rad")
    assert_allclose(si.x0, [152.4, 0.064, 0.064, 0.0], rtol=1e-12)
    lon = to_si(load_model("f16_longitudinal"))
    assert lon.states[:3] == ("h_m", "theta_rad", "v_mps")
    assert_allclose(lon.x0[[0, 2]], [3048.0, 152.4], rtol=1e-12)


@pytest.mark.parametrize("name", ["f16_longitudinal", "afti_f16_coupled", "reduced_longitudinal"])
def test_to_si_maps_step_responses(name: str) -> None:
    model = load_model(name)
    si = to_si(model)
    t = np.linspace(0.0, 5.0, 251)
    u = np.zeros((t.size, model.n_inputs))
    u[:, 0], u[:, -1] = 0.01, -0.005  # a step on the first and last inputs
    response = {}
    for key, m in (("ft", model), ("si", si)):
        _, y, x = scipy.signal.lsim((m.A, m.B, m.H @ m.C, np.zeros((m.H.shape[0], m.n_inputs))),
                                    u, t)
        response[key] = (np.atleast_2d(y.T).T, x)
    factor_x = np.where([s.endswith(("_ft", "_fps")) for s in model.states], 0.3048, 1.0)
    factor_z = np.where([s.endswith(("_ft", "_fps")) for s in model.cvs], 0.3048, 1.0)
    scale = np.abs(response["si"][1]).max()
    assert scale > 0.0
    assert_allclose(response["si"][1], response["ft"][1] * factor_x, rtol=1e-7,
                    atol=1e-9 * scale)
    assert_allclose(response["si"][0], response["ft"][0] * factor_z, rtol=1e-7,
                    atol=1e-9 * scale)


def test_to_si_leaves_an_si_model_unchanged() -> None:
    model = load_model("generic_longitudinal")
    si = to_si(model)
    for attr in ("A", "B", "C", "H"):
        assert_allclose(getattr(si, attr), getattr(model, attr), rtol=0, atol=0)
    assert si.states == model.states


# --- ZOH discretisation ------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ERRATA_EIGENVALUES))
@pytest.mark.parametrize("dt_s", [0.01, 0.05])
def test_discretize_matches_cont2discrete(name: str, dt_s: float) -> None:
    model = load_model(name)
    disc = model.discretize(dt_s)
    ad, bd, *_ = scipy.signal.cont2discrete(
        (model.A, model.B, model.C, np.zeros((model.C.shape[0], model.n_inputs))), dt_s,
        method="zoh")
    assert_allclose(disc.A, ad, rtol=1e-10, atol=1e-12)
    assert_allclose(disc.B, bd, rtol=1e-10, atol=1e-12)
    # Eigenvalues of Ad are exp(lambda dt) of the continuous ones.
    assert_allclose(_sorted(np.linalg.eigvals(disc.A)), _sorted(np.exp(model.eigenvalues() * dt_s)),
                    rtol=1e-8, atol=1e-10)


def test_discrete_input_matrix_is_the_integral_of_the_exponential() -> None:
    # Independent of the block exponential: Bd = (integral_0^dt e^{As} ds) B by Simpson's rule.
    model = load_model("reduced_lateral")
    dt_s, k = 0.05, 200
    s = np.linspace(0.0, dt_s, 2 * k + 1)
    weights = np.ones(s.size)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    integral = sum(w * scipy.linalg.expm(model.A * si) for w, si in zip(weights, s, strict=True))
    integral *= (s[1] - s[0]) / 3.0
    assert_allclose(model.discretize(dt_s).B, integral @ model.B, rtol=1e-9, atol=1e-14)


# --- malformed files ---------------------------------------------------------------------

def _good() -> dict:
    return yaml.safe_load(model_path("reduced_lateral").read_text(encoding="utf-8"))


def _write(folder: Path, data: object, stem: str = "bad") -> Path:
    path = folder / f"{stem}.yaml"
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data, encoding="utf-8")
    return path


MALFORMED: dict[str, tuple[Callable[[dict], object], str]] = {
    "missing-A": (lambda d: d.pop("A"), "missing key(s) A"),
    "short-row": (lambda d: d["B"][2].pop(), "'B' has rows of different lengths"),
    "wrong-shape": (lambda d: d["C"].pop(), "'C' is 3x4, expected 4x4"),
    "text-entry": (lambda d: d["A"][3].__setitem__(1, "2e-3"),
                   "'A[3][1]' = '2e-3' is not a number"),
    "bool-entry": (lambda d: d["H"][0].__setitem__(0, True), "'H[0][0]'"),
    "nan-entry": (lambda d: d["A"][0].__setitem__(0, float("nan")), "'A[0][0]'"),
    "x0-length": (lambda d: d["operating_point"]["x0"].pop(), "'operating_point.x0' has 3"),
    "repeated-name": (lambda d: d["states"].__setitem__(1, "beta_rad"), "'states' repeats"),
    "name-not-text": (lambda d: d["inputs"].__setitem__(0, 3), "'inputs[0]'"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_file_names_file_and_key(tmp_path: Path, case: str) -> None:
    edit, message = MALFORMED[case]
    data = _good()
    edit(data)
    path = _write(tmp_path, data)
    with pytest.raises(ModelError) as info:
        load_model_file(path)
    assert str(path) in str(info.value)
    assert message in str(info.value)


def test_not_yaml_and_not_a_mapping(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="not valid YAML"):
        load_model_file(_write(tmp_path, "A: [1, 2\n", "broken"))
    with pytest.raises(ModelError, match="must be a mapping"):
        load_model_file(_write(tmp_path, "- 1\n- 2\n", "listy"))


def test_missing_model_lists_the_available_ones(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    good = _good()
    monkeypatch.setenv("FLIGHTSIM_ROOT", str(tmp_path))
    folder = tmp_path / "aircraft" / "thesis"
    folder.mkdir(parents=True)
    _write(folder, good, "only_one")
    assert available_models() == ["only_one"]
    assert isinstance(load_model("only_one"), LinearModel)
    with pytest.raises(ModelError, match=r"nope\.yaml: no such model file.*only_one"):
        load_model("nope")


@settings(max_examples=30, deadline=None)
@given(key=st.sampled_from(["A", "B", "C", "H"]), data=st.data())
def test_any_bad_entry_is_reported_at_its_path(tmp_path_factory: pytest.TempPathFactory,
                                               key: str, data: st.DataObject) -> None:
    model = _good()
    i = data.draw(st.integers(0, len(model[key]) - 1), label="row")
    j = data.draw(st.integers(0, len(model[key][i]) - 1), label="column")
    model[key][i][j] = data.draw(st.sampled_from(["x", None, [1.0], float("inf")]), label="bad")
    path = _write(tmp_path_factory.mktemp("bad"), model)
    with pytest.raises(ModelError, match=rf"key '{key}\[{i}\]\[{j}\]'"):
        load_model_file(path)
