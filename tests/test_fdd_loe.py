"""LOE estimate (eq. 57): exact ratios, clipping, holding, and the folded transform against a
straightforward moving average + numpy rfft reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from controllers.fdd.loe import LOEEstimator, loe_from_signals

MV, MV2 = 8, 32


def _sinusoid(n_samples: int, bin_index: int, amplitude: float, phase: float = 0.0,
              offset: float = 0.0) -> np.ndarray:
    k = np.arange(n_samples)
    return offset + amplitude * np.sin(2 * np.pi * bin_index * k / MV2 + phase)


def _reference(u, uf, *, ma_length, fft_length, min_amplitude, bins="nonzero",
               window="rectangular", lag_samples=0, update_every=1, bin_gain=None):
    """The plain reading of §3.2.1: moving averages, window, rfft, ratio at U's peak bin."""
    n_samples, m = u.shape
    u_lag = np.vstack([np.zeros((lag_samples, m)), u])[:n_samples]
    taper = np.ones(fft_length) if window == "rectangular" else np.hanning(fft_length + 2)[1:-1]
    loe, held = np.zeros(m), np.ones(m, dtype=bool)
    out_loe, out_held = [], []
    raw = fft_length + ma_length - 1 + lag_samples
    for k in range(n_samples):
        if k + 1 >= raw and (k + 1 - raw) % update_every == 0:
            wu, wf = (np.array([sig[j - ma_length + 1: j + 1].mean(axis=0)
                                for j in range(k - fft_length + 1, k + 1)])
                      for sig in (u_lag, uf))
            if bins == "nonzero":
                wu, wf = wu - wu.mean(axis=0), wf - wf.mean(axis=0)
            su = np.abs(np.fft.rfft(wu * taper[:, None], axis=0))
            sf = np.abs(np.fft.rfft(wf * taper[:, None], axis=0))
            first = 1 if bins == "nonzero" else 0
            for i in range(m):
                b = first + int(np.argmax(su[first:, i]))
                scale = (1.0 if b in (0, fft_length // 2) else 2.0) / taper.sum()
                if su[b, i] * scale > min_amplitude:
                    gain = 1.0 if bin_gain is None else bin_gain[i][b]
                    loe[i] = np.clip(sf[b, i] / su[b, i] / gain - 1.0, -1.0, 0.0)
                    held[i] = False
                else:
                    held[i] = True
        elif k + 1 < raw:
            held[:] = True
        out_loe.append(loe.copy())
        out_held.append(held.copy())
    return np.array(out_loe), np.array(out_held)


@settings(max_examples=60, deadline=None)
@given(ratio=st.floats(0.0, 1.6), bin_index=st.integers(1, 15),
       amplitude=st.floats(1e-3, 10.0), phase=st.floats(0.0, 6.3),
       offset_u=st.floats(-5.0, 5.0), offset_f=st.floats(-5.0, 5.0))
def test_exact_ratio_at_a_bin_frequency(ratio, bin_index, amplitude, phase, offset_u, offset_f):
    # Û_f = c·U at a whole number of periods per window: f̂ = clip(c − 1) exactly; constant
    # offsets (trim mismatch) do not matter with the nonzero bins.
    n = 3 * (MV + MV2)
    u = _sinusoid(n, bin_index, amplitude, phase, offset_u)
    uf = ratio * (u - offset_u) + offset_f
    est = loe_from_signals(np.column_stack([u, u]), np.column_stack([uf, uf]),
                           ma_length=MV, fft_length=MV2)
    expected = min(0.0, max(-1.0, ratio - 1.0))
    valid = ~est.held[:, 0]
    if bin_index % (MV2 // MV) == 0:
        # The moving average nulls a sinusoid of 4, 8, 12 periods per window: always held.
        assert not valid.any()
        return
    assert not valid[: MV + MV2 - 2].any() and valid[MV + MV2 - 2:].all()
    assert_allclose(est.loe[valid, 0], expected, atol=1e-9)
    assert np.all((est.loe >= -1.0) & (est.loe <= 0.0))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), bins=st.sampled_from(["nonzero", "any"]),
       window=st.sampled_from(["rectangular", "hann"]), lag=st.integers(0, 3),
       update_every=st.integers(1, 3), ma_length=st.sampled_from([1, 4, 8]))
def test_folded_transform_equals_the_plain_fft(seed, bins, window, lag, update_every,
                                               ma_length):
    rng = np.random.default_rng(seed)
    n = 120
    u = rng.standard_normal((n, 2)) + np.array([0.3, -0.2])
    uf = 0.7 * u + 0.05 * rng.standard_normal((n, 2))
    gain = rng.uniform(0.8, 1.2, size=(2, MV2 // 2 + 1))
    settings_ = dict(ma_length=ma_length, fft_length=MV2, min_amplitude=0.05, bins=bins,
                     window=window, lag_samples=lag, update_every=update_every, bin_gain=gain)
    est = loe_from_signals(u, uf, **settings_)
    ref_loe, ref_held = _reference(u, uf, **settings_)
    assert_allclose(est.loe, ref_loe, atol=1e-10)
    np.testing.assert_array_equal(est.held, ref_held)


def test_held_while_the_input_has_too_little_energy():
    n = 200
    u = _sinusoid(n, 2, 0.1)
    u[120:] = 0.0  # the excitation stops: the last estimate is held
    est = LOEEstimator(1, ma_length=MV, fft_length=MV2, min_amplitude=1e-3)
    out = [est.update([a], [0.6 * a]) for a in u]
    loe = np.array([o.loe[0] for o in out])
    held = np.array([o.held[0] for o in out])
    assert held[: MV + MV2 - 2].all()
    assert not held[60:110].any()
    assert_allclose(loe[60:110], -0.4, atol=1e-12)
    assert held[-1] and loe[-1] == pytest.approx(-0.4, abs=1e-12)
    assert est.amplitude[0] < 1e-3
    # The amplitude is that of the averaged sinusoid (the moving average attenuates bin 2).
    est2 = LOEEstimator(1, ma_length=1, fft_length=MV2)
    for a in _sinusoid(MV2, 2, 0.1):
        est2.update([a], [a])
    assert est2.amplitude[0] == pytest.approx(0.1, rel=1e-12)
    assert est2.dominant_bin[0] == 2


def test_dc_bin_is_used_only_when_allowed():
    n = 100
    u = np.full(n, 0.2)
    uf = np.full(n, 0.15)
    nonzero = loe_from_signals(u[:, None], uf[:, None], ma_length=MV, fft_length=MV2,
                               min_amplitude=1e-6)
    assert nonzero.held[-1, 0] and nonzero.loe[-1, 0] == 0.0
    dc = loe_from_signals(u[:, None], uf[:, None], ma_length=MV, fft_length=MV2,
                          min_amplitude=1e-6, bins="any")
    assert not dc.held[-1, 0]
    assert dc.loe[-1, 0] == pytest.approx(-0.25, abs=1e-12)


def test_lag_aligns_a_delayed_estimate():
    n = 200
    u = _sinusoid(n, 1, 0.05) + _sinusoid(n, 3, 0.02)
    uf = 0.5 * np.concatenate([np.zeros(2), u[:-2]])  # Û_f two samples late
    aligned = loe_from_signals(u[:, None], uf[:, None], ma_length=MV, fft_length=MV2,
                               lag_samples=2)
    assert_allclose(aligned.loe[-50:, 0], -0.5, atol=1e-12)


def test_invalid_settings_are_refused():
    with pytest.raises(ValueError, match="fft_length must be an integer ≥ 4"):
        LOEEstimator(2, ma_length=8, fft_length=2)
    with pytest.raises(ValueError, match="bins"):
        LOEEstimator(2, ma_length=8, fft_length=32, bins="dc")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="initial_loe"):
        LOEEstimator(2, ma_length=8, fft_length=32, initial_loe=0.5)
    with pytest.raises(ValueError, match="bin_gain"):
        LOEEstimator(2, ma_length=8, fft_length=32, bin_gain=np.ones((2, 5)))
    with pytest.raises(ValueError, match="min_amplitude"):
        LOEEstimator(2, ma_length=8, fft_length=32, min_amplitude=-1.0)
