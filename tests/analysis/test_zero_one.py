"""Gottwald-Melbourne 0-1 test on systems whose regular or chaotic nature is known."""
import numpy as np
import pytest

from analysis_systems import logistic, ueda_rhs
from vibrator_analysis.forced_rk4 import rk4_periodic_integrator
from vibrator_analysis.zero_one_test import is_chaotic, mean_square_displacement, zero_one_test


def _ueda_strobe(B, x0, periods=1500, transient=200):
    integ = rk4_periodic_integrator(ueda_rhs)
    pars = np.array([[1.0, 0.05, B]])
    strobe, _ = integ(pars, np.array([x0]), transient, 64)
    strobe, _ = integ(pars, strobe[:, -1], periods, 64)
    return strobe[0, 1:, 0]


def test_ueda_chaotic_gives_k_near_one():
    K = zero_one_test(_ueda_strobe(7.5, [2.5, 0.0])).K
    assert K > 0.9
    assert is_chaotic(K)


def test_ueda_periodic_gives_k_near_zero():
    K = zero_one_test(_ueda_strobe(0.5, [0.5, 0.0])).K
    assert abs(K) < 0.1
    assert not is_chaotic(K)


def _logistic_series(r, n=3000):
    f, _ = logistic(r)
    x = np.array([0.3])
    for _ in range(2000):
        x = f(x)
    out = np.empty(n)
    for i in range(n):
        x = f(x)
        out[i] = x[0]
    return out


@pytest.mark.parametrize('r, chaotic', [(4.0, True), (3.9, True), (3.55, False), (3.83, False)])
def test_logistic(r, chaotic):
    K = zero_one_test(_logistic_series(r)).K
    assert (K > 0.9) if chaotic else (abs(K) < 0.1)


def test_quasi_periodic_rotation_is_regular():
    # Two incommensurate frequencies: regular, though not periodic.
    j = np.arange(3000)
    phi = np.cos(np.sqrt(2.0) * j) + 0.5 * np.cos(np.sqrt(3.0) * j)
    assert abs(zero_one_test(phi).K) < 0.1


def test_mean_square_displacement_fft_matches_direct_sum():
    rng = np.random.default_rng(3)
    phi = rng.standard_normal(300)
    c = np.array([0.9, 2.1])
    M = mean_square_displacement(phi, c, 30)
    j = np.arange(1, 301)
    for ic, cc in enumerate(c):
        p = np.cumsum(phi * np.cos(j * cc))
        q = np.cumsum(phi * np.sin(j * cc))
        for n in (1, 7, 30):
            direct = np.mean((p[n:] - p[:-n]) ** 2 + (q[n:] - q[:-n]) ** 2)
            assert abs(M[ic, n - 1] - direct) < 1e-9 * direct


def test_reproducible_and_validated():
    phi = _logistic_series(4.0, 500)
    assert zero_one_test(phi).K == zero_one_test(phi).K
    with pytest.raises(ValueError, match='N >= 100'):
        zero_one_test(np.ones(50))
    bad = phi.copy()
    bad[3] = np.inf
    with pytest.raises(ValueError, match='NaN or inf'):
        zero_one_test(bad)
