"""Orbit diagrams: known periods, known chaos, and the effect of the continuation direction."""
import numba
import numpy as np
import pytest

from analysis_systems import duffing_rhs, hb_folds, ueda_rhs
from vibrator_analysis.bifurcation import orbit_diagram, parameter_rows
from vibrator_analysis.forced_rk4 import rk4_periodic_integrator


@numba.njit(cache=True)
def _rotating_cycle(t, y, p, out):
    # z' = (i w + 1 - |z|**2) z with w = Omega/k: an attracting unit circle run at angular
    # speed Omega/k. Sampled once per drive period 2 pi/Omega it advances by 2 pi/k: an
    # exact period-k stroboscopic orbit, z(t) = exp(i Omega t/k) from z(0) = 1.
    w = p[0] / p[1]
    g = 1.0 - y[0] * y[0] - y[1] * y[1]
    out[0] = -w * y[1] + g * y[0]
    out[1] = w * y[0] + g * y[1]


def test_known_periods_and_analytic_samples():
    integ = rk4_periodic_integrator(_rotating_cycle)
    Om, T = 2.0, np.pi
    od = orbit_diagram(integ, [Om, 1.0], [1.0, 2.0, 4.0, 3.0], [1.0, 0.0], column=1,
                       transient=10, n_samples=16, steps_per_period=128, continuation='none',
                       phase=0.7)
    np.testing.assert_array_equal(od.period[0], [1, 2, 3, 4])
    for i, k in enumerate(od.values):
        t = 10 * T + (0.7 + 2 * np.pi * np.arange(16)) / Om
        exact = np.stack([np.cos(Om * t / k), np.sin(Om * t / k)], axis=1)
        # The phase on the cycle is neutral, so RK4's phase error accumulates: about
        # t w (w h)**4 / 120 = 8e-6 at t = 80, w = 2, h = pi/128.
        np.testing.assert_allclose(od.samples[0, i], exact, atol=2e-5)
    assert od.continuation == 'none' and not od.chaotic.any()
    up = orbit_diagram(integ, [Om, 1.0], [1.0, 2.0, 4.0, 3.0], [1.0, 0.0], column=1,
                       transient=10, n_samples=16, steps_per_period=128, continuation='up')
    np.testing.assert_array_equal(up.period[0], [1, 2, 3, 4])


def test_chaos_flag_on_ueda():
    integ = rk4_periodic_integrator(ueda_rhs)
    od = orbit_diagram(integ, [1.0, 0.05, 7.5], [0.5, 7.5], [2.5, 0.0], column=2,
                       transient=200, n_samples=600, steps_per_period=64, continuation='none')
    assert od.period[0, 0] == 1 and od.K[0, 0] == 0.0 and not od.chaotic[0, 0]
    assert od.period[0, 1] == 0 and od.K[0, 1] > 0.9 and od.chaotic[0, 1]


def test_continuation_direction_shows_the_hysteresis():
    zeta, beta, F = 0.02, 0.1, 0.06
    lo, hi = hb_folds(zeta, beta, F, 0.9, 1.2)
    integ = rk4_periodic_integrator(duffing_rhs)
    om = np.array([1.0, 1.04, 0.5 * (lo + hi), 1.10, 1.13])
    kw = dict(transient=300, n_samples=8, steps_per_period=64)
    up = orbit_diagram(integ, [1.0, zeta, beta, F], om, [0.0, 0.0], continuation='up', **kw)
    down = orbit_diagram(integ, [1.0, zeta, beta, F], om, [0.0, 0.0], continuation='down',
                         **kw)
    r_up = np.hypot(*up.samples[0, :, 0].T)
    r_dn = np.hypot(*down.samples[0, :, 0].T)
    inside = (om > lo) & (om < hi)
    assert np.all(np.abs(r_up - r_dn)[inside] > 0.3)         # two attractors, two answers
    np.testing.assert_allclose(r_up[~inside], r_dn[~inside], rtol=1e-6)
    assert up.continuation == 'up' and down.continuation == 'down'
    np.testing.assert_array_equal(up.values, np.sort(om))


def test_parameter_rows_and_validation():
    rows = parameter_rows([1.0, 2.0, 3.0], 1, [5.0, 6.0])
    np.testing.assert_array_equal(rows, [[1, 5, 3], [1, 6, 3]])
    integ = rk4_periodic_integrator(duffing_rhs)
    with pytest.raises(ValueError, match='continuation'):
        orbit_diagram(integ, [1.0, 0.1, 0.0, 0.1], [1.0], [0.0, 0.0], continuation='sideways')
    with pytest.raises(ValueError, match='column'):
        orbit_diagram(integ, [1.0, 0.1, 0.0, 0.1], [1.0], [0.0, 0.0], column=9)


def test_classify_samples_on_constructed_sets():
    from vibrator_analysis.bifurcation import classify_samples
    rng = np.random.default_rng(0)
    sets = np.stack([np.tile([[0.5, 0.1], [0.2, -0.3]], (100, 1)),      # period 2
                     rng.uniform(-1, 1, (200, 2))])                      # iid noise: K ~ 1
    period, K, chaotic = classify_samples(sets)
    np.testing.assert_array_equal(period, [2, 0])
    assert K[0] == 0.0 and K[1] > 0.9
    np.testing.assert_array_equal(chaotic, [False, True])


def test_rows_advance_together_like_separate_runs():
    # The (Omega, Y)-grid form: one row per second parameter, every row continued in Omega.
    integ = rk4_periodic_integrator(duffing_rhs)
    rows = np.array([[1.0, 0.02, 0.1, 0.06], [1.0, 0.05, 0.1, 0.2]])
    om = np.linspace(1.0, 1.1, 4)
    kw = dict(transient=100, n_samples=4, steps_per_period=64, continuation='up')
    both = orbit_diagram(integ, rows, om, [0.0, 0.0], **kw)
    for b in range(2):
        one = orbit_diagram(integ, rows[b], om, [0.0, 0.0], **kw)
        np.testing.assert_array_equal(both.samples[b], one.samples[0])
    assert both.samples.shape == (2, 4, 4, 2)
