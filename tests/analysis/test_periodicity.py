"""Period-k detection on constructed sequences and on the logistic period-doubling cascade."""
import numpy as np
import pytest

from analysis_systems import logistic
from vibrator_analysis.periodicity import detect_period, period_orbit, return_residuals


@pytest.mark.parametrize('k', [1, 2, 4, 3, 7])
def test_constructed_period_k_with_noise_below_tolerance(k):
    rng = np.random.default_rng(k)
    cycle = rng.uniform(-1.0, 1.0, (k, 2))
    pts = np.tile(cycle, (200 // k + 1, 1))[:200]
    pts = pts + 1e-9 * rng.standard_normal(pts.shape)      # below rtol*scale = 1e-6
    assert detect_period(pts, max_period=16, rtol=1e-6) == k


def test_noise_above_tolerance_is_not_periodic():
    rng = np.random.default_rng(0)
    pts = np.tile([[0.3, 0.1], [0.9, -0.4]], (50, 1)) + 1e-4 * rng.standard_normal((100, 2))
    assert detect_period(pts, rtol=1e-6) == 0
    assert detect_period(pts, rtol=1e-3) == 2


def test_transient_drift_is_not_called_periodic():
    # A decaying approach to a fixed point: consecutive points differ by 1e-3 at the start.
    pts = (1.0 + 1e-3 * 0.5 ** np.arange(40))[:, None]
    assert detect_period(pts, rtol=1e-6) == 0
    assert detect_period(pts[30:], rtol=1e-6) == 1


def _logistic_orbit(r, n=512, transient=20000):
    f, _ = logistic(r)
    x = np.array([0.3])
    for _ in range(transient):
        x = f(x)
    out = np.empty(n)
    for i in range(n):
        x = f(x)
        out[i] = x[0]
    return out


@pytest.mark.parametrize('r, k', [(2.8, 1), (3.2, 2), (3.5, 4), (3.55, 8), (3.83, 3)])
def test_logistic_cascade_and_period_three_window(r, k):
    assert detect_period(_logistic_orbit(r), max_period=32, rtol=1e-8) == k


def test_logistic_chaos_has_no_period():
    assert detect_period(_logistic_orbit(4.0), max_period=32, rtol=1e-6) == 0


def test_period_two_points_are_the_analytic_two_cycle():
    # Two-cycle of x -> r x (1 - x): x = [r + 1 +- sqrt((r + 1)(r - 3))]/(2 r).
    r = 3.2
    orbit = np.sort(period_orbit(_logistic_orbit(r)[:, None], 2)[:, 0])
    exact = np.sort((r + 1 + np.array([-1, 1]) * np.sqrt((r + 1) * (r - 3))) / (2 * r))
    np.testing.assert_allclose(orbit, exact, rtol=1e-12)


def test_batch_and_nan():
    seqs = np.stack([np.tile([1.0, 2.0], 20), np.tile([1.0, 2.0, 3.0, 4.0], 10)])
    np.testing.assert_array_equal(detect_period(seqs[..., None]), [2, 4])
    bad = seqs.copy()
    bad[0, 5] = np.nan
    assert detect_period(bad[..., None])[0] == 0
    res, _ = return_residuals(np.arange(5.0), max_period=4)
    assert np.isnan(res[2]) and np.isnan(res[3])        # N < 2p: not testable


@pytest.mark.parametrize('kw, word', [({'rtol': -1.0}, 'rtol'), ({'max_period': 0}, 'max_period'),
                                      ({'rtol': 0.0, 'atol': 0.0}, 'tolerance')])
def test_bad_arguments(kw, word):
    with pytest.raises(ValueError, match=word):
        detect_period(np.ones(10), **kw)
