"""Poincare sections against analytic trajectories."""
import numba
import numpy as np
import pytest

from vibrator_analysis.forced_rk4 import rk4_periodic_integrator
from vibrator_analysis.poincare import (detect_crossings, hyperplane_section, phase_section,
                                        stroboscopic_section, strobe_times)


@numba.njit(cache=True)
def _forced_linear(t, y, p, out):
    # x'' + 2 zeta x' + x = F cos(Omega t); row (Omega, zeta, F)
    out[0] = y[1]
    out[1] = -2.0 * p[1] * y[1] - y[0] + p[2] * np.cos(p[0] * t)


def _steady(t, Om, zeta, F):
    """Analytic steady state of the forced linear oscillator: x, x'."""
    H = F / (1.0 - Om ** 2 + 2j * zeta * Om)
    z = H * np.exp(1j * Om * t)
    return np.stack([z.real, (1j * Om * z).real], axis=-1)


@pytest.mark.parametrize('phase', [0.0, np.pi / 2, 1.0, 2 * np.pi + 1.0, -0.5])
def test_stroboscopic_section_at_explicit_phase_matches_analytic(phase):
    Om, zeta, F = 1.3, 0.2, 0.7
    integ = rk4_periodic_integrator(_forced_linear)
    spp = 128
    pars = np.array([[Om, zeta, F]])
    x0 = _steady(0.0, Om, zeta, F)[None]          # start on the steady state
    _, full = integ(pars, x0, 6, spp, True)
    sec = stroboscopic_section(full, spp, phase)[0]
    exact = _steady((phase % (2 * np.pi)) / Om, Om, zeta, F)
    assert sec.shape[0] >= 5
    # RK4 at h = 2 pi/(1.3 * 128) has a global error ~1e-8; cubic interpolation ~1e-8.
    np.testing.assert_allclose(sec, np.broadcast_to(exact, sec.shape), atol=1e-7)


def test_strobe_times():
    t = strobe_times(2.0, 1.0, 0.0, 10.0)
    np.testing.assert_allclose(t, (1.0 + 2 * np.pi * np.arange(4)) / 2.0)


@pytest.mark.parametrize('use_dydt', [True, False])
def test_hyperplane_section_with_direction(use_dydt):
    # y = (cos t, -sin t): a . y = cos t - 0.3 crosses upward where cos t rises through 0.3.
    t = np.linspace(0.0, 6 * np.pi, 301)
    y = np.stack([np.cos(t), -np.sin(t)], axis=1)
    dydt = np.stack([-np.sin(t), -np.cos(t)], axis=1) if use_dydt else None
    tu, pu = hyperplane_section(t, y, normal=[1.0, 0.0], offset=0.3, direction=1, dydt=dydt)
    td, pd = hyperplane_section(t, y, normal=[1.0, 0.0], offset=0.3, direction=-1, dydt=dydt)
    tb, _ = hyperplane_section(t, y, normal=[1.0, 0.0], offset=0.3, direction=0, dydt=dydt)
    a = np.arccos(0.3)
    np.testing.assert_allclose(tu, 2 * np.pi * np.arange(1, 4) - a, atol=2e-6)
    np.testing.assert_allclose(td, 2 * np.pi * np.arange(3) + a, atol=2e-6)
    assert tb.size == tu.size + td.size
    np.testing.assert_allclose(pu[:, 0], 0.3, atol=1e-6)
    np.testing.assert_allclose(pu[:, 1], np.sin(a), atol=2e-6)     # -sin(2 pi k - a) = sin a
    np.testing.assert_allclose(pd[:, 1], -np.sin(a), atol=2e-6)


def test_hermite_is_fourth_order():
    # Max error over many crossings (their position inside the step varies), halving h.
    errs = []
    for h in (0.2, 0.1, 0.05):
        t = np.arange(0.0, 40 * np.pi, h)
        y = np.stack([np.cos(t), -np.sin(t)], axis=1)
        dydt = np.stack([-np.sin(t), -np.cos(t)], axis=1)
        tt, _ = hyperplane_section(t, y, normal=[0.0, 1.0], offset=0.5, direction=1, dydt=dydt)
        # -sin t rises through 0.5 at t = pi + asin(0.5) + 2 pi k
        exact = np.pi + np.arcsin(0.5) + 2 * np.pi * np.arange(tt.size)
        errs.append(np.max(np.abs(tt - exact)))
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert min(order) > 3.7


def test_phase_section_of_a_chirp():
    # Drive phase theta = t + 0.01 t**2; the section at theta = 2 pi k + 0.4 of y = (t, t**2).
    t = np.linspace(0.0, 60.0, 6001)
    th = t + 0.01 * t ** 2
    y = np.stack([t, t ** 2], axis=1)
    times, pts = phase_section(t, y, th, 0.4)
    k = np.arange(times.size)
    exact = (-1.0 + np.sqrt(1.0 + 0.04 * (2 * np.pi * k + 0.4))) / 0.02
    np.testing.assert_allclose(times, exact, atol=2e-5)   # linear phase inverse: O(h**2)
    np.testing.assert_allclose(pts[:, 1], times ** 2, rtol=1e-9, atol=1e-9)


def test_detect_crossings_and_validation():
    g = np.array([-1.0, 0.0, 1.0, -1.0, -2.0, 3.0])
    np.testing.assert_array_equal(detect_crossings(g, 1), [0, 4])
    np.testing.assert_array_equal(detect_crossings(g, -1), [2])
    with pytest.raises(ValueError, match='direction'):
        detect_crossings(g, 2)
    with pytest.raises(ValueError, match='normal'):
        hyperplane_section(np.arange(5.0), np.zeros((5, 2)), normal=[0.0, 0.0])
    with pytest.raises(ValueError, match='increasing'):
        hyperplane_section(np.array([0, 1, 1, 2.0]), np.zeros((4, 1)), normal=[1.0])


def test_phase_section_stream_matches_one_record_and_unwraps():
    from vibrator_analysis.poincare import PhaseSectionStream
    # A circle run by a chirped phase: at theta = phi + 2 pi k the point is (cos phi, sin phi).
    t = np.linspace(0.0, 80.0, 8001)
    th = 1.3 * t + 0.004 * t ** 2
    y = np.stack([np.cos(th), np.sin(th)], axis=1)
    _, whole = phase_section(t, y, th, 0.9)
    stream = PhaseSectionStream(0.9, max_points=500)
    got = []
    for s in np.array_split(np.arange(t.size), 23):
        _, pts = stream.update(t[s], y[s], np.mod(th[s], 2 * np.pi))   # wrapped phase
        got.append(pts)
    got = np.concatenate(got)
    assert got.shape == whole.shape
    np.testing.assert_allclose(got, whole, atol=1e-9)
    np.testing.assert_allclose(got, np.broadcast_to([np.cos(0.9), np.sin(0.9)], got.shape),
                               atol=1e-6)
    assert stream.points.shape == whole.shape
