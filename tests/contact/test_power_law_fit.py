"""Power-law fit: exact recovery, confidence-interval coverage, window, validation."""
import numpy as np
import pytest

from vibrator_sim.contact.power_law_fit import FitWindow, fit_power_law, select_window


@pytest.mark.parametrize('method', ['linear', 'loglog'])
@pytest.mark.parametrize('k, n', [(4.2e10, 2.3), (1.5e9, 1.046), (8.0e6, 0.7)])
def test_exact_recovery(method, k, n):
    x = np.linspace(2e-4, 6e-3, 12)
    r = fit_power_law(x, k * x ** n, method=method)
    assert r.n == pytest.approx(n, rel=1e-9)
    assert r.k == pytest.approx(k, rel=1e-7)
    assert r.r_squared == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize('method', ['linear', 'loglog'])
def test_confidence_interval_coverage_with_noise(method):
    # 95 % intervals must cover the truth in about 95 % of noisy repetitions.
    rng = np.random.default_rng(11)
    k, n = 3e9, 1.8
    x = np.linspace(5e-4, 5e-3, 15)
    f0 = k * x ** n
    hits_n = hits_k = 0
    trials = 300
    for _ in range(trials):
        if method == 'linear':
            f = f0 + rng.normal(0.0, 0.02 * f0.max(), x.size)
        else:
            f = f0 * np.exp(rng.normal(0.0, 0.03, x.size))
        r = fit_power_law(x, f, method=method)
        hits_n += r.ci_n[0] <= n <= r.ci_n[1]
        hits_k += r.ci_k[0] <= k <= r.ci_k[1]
    assert 0.90 <= hits_n / trials <= 0.99
    assert 0.88 <= hits_k / trials <= 0.99


def test_window_selects_first_contact_to_margin():
    x = np.linspace(0, 1e-2, 11)
    f = 1e10 * x ** 2
    Ft = 5e5
    xs, fs, complete = select_window(x, f, Ft, FitWindow(0.0, 1.2))
    assert complete
    assert xs[0] > 0 and np.all(fs <= 1.2 * Ft) and np.all(fs > 0)
    assert xs.size == np.count_nonzero((x > 0) & (f <= 1.2 * Ft))
    _, _, complete = select_window(x, f, 10 * f.max(), FitWindow())
    assert not complete


def test_fitted_callable_is_unilateral():
    x = np.linspace(1e-3, 4e-3, 5)
    r = fit_power_law(x, 2e9 * x ** 1.5)
    assert r(np.array([-1e-3, 0.0])).tolist() == [0.0, 0.0]


@pytest.mark.parametrize('kwargs, match', [
    (dict(method='cubic'), 'method'), (dict(confidence=1.0), 'confidence')])
def test_bad_arguments(kwargs, match):
    x = np.linspace(1e-3, 4e-3, 5)
    with pytest.raises(ValueError, match=match):
        fit_power_law(x, x, **kwargs)


def test_too_few_points_and_nonpositive():
    with pytest.raises(ValueError, match='>= 3'):
        fit_power_law(np.array([1e-3, 2e-3]), np.array([1.0, 2.0]))
    with pytest.raises(ValueError, match='> 0'):
        fit_power_law(np.array([0.0, 1e-3, 2e-3]), np.array([0.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match='f_max_frac'):
        FitWindow(0.5, 0.4)
