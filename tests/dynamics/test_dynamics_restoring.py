"""Restoring-force models: limits, derivatives, no NaN, the Taylor cubic's extra zeros."""
import numpy as np
import pytest
from scipy.integrate import quad

from vibrator_sim.dynamics import restoring as R

X = np.linspace(-3.0, 2.0, 1001)


@pytest.mark.parametrize('model', R.MODELS)
@pytest.mark.parametrize('n', [0.6, 1.0, 1.046, 2.1, 2.333])
def test_no_nan_and_tangent_at_equilibrium(model, n):
    h = R.restoring_force(X, n, model)
    dh = R.restoring_stiffness(X[X != -1.0], n, model)
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(dh))
    assert R.restoring_force(0.0, n, model) == 0.0
    assert R.restoring_stiffness(0.0, n, model) == pytest.approx(1.0, rel=1e-15)


@pytest.mark.parametrize('model', R.MODELS)
@pytest.mark.parametrize('n', [1.046, 1.653, 2.333])
def test_derivative_matches_central_difference(model, n):
    x = X[np.abs(X + 1.0) > 1e-3]
    eps = 1e-6
    fd = (R.restoring_force(x + eps, n, model) - R.restoring_force(x - eps, n, model)) / (2 * eps)
    assert np.allclose(R.restoring_stiffness(x, n, model), fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize('model', R.MODELS)
def test_potential_is_integral_of_force(model):
    n = 1.653
    for x in (-2.5, -0.7, 0.4, 1.5):
        val, _ = quad(lambda s: float(R.restoring_force(s, n, model)), 0.0, x, points=[-1.0],
                      epsabs=1e-13, limit=200)
        # quad's own error near the surface, where h'' ~ (x+1)**(n-2) is singular, is ~1e-11.
        assert R.restoring_potential(x, n, model) == pytest.approx(val, abs=1e-9)


def test_exact_is_unilateral():
    n = 2.1
    out = X[X < -1.0]
    assert np.all(R.restoring_force(out, n) == -1.0 / n)   # only the static load is left
    assert np.all(R.restoring_stiffness(out, n) == 0.0)


def test_taylor_is_the_series_of_exact():
    # Cubic Taylor polynomial of ((1 + x)**n - 1)/n: coefficients 1, (n-1)/2, (n-1)(n-2)/6.
    n = 2.333
    for x in (1e-2, 2e-2, 4e-2):
        err = R.restoring_force(x, n) - R.restoring_force(x, n, 'taylor')
        fourth = (n - 1) * (n - 2) * (n - 3) / 24 * x ** 4
        assert err == pytest.approx(fourth, rel=0.1)


@pytest.mark.parametrize('n, count', [(0.5, 0), (1.046, 2), (1.653, 2), (2.0, 1), (2.1, 2),
                                      (2.333, 2), (2.6, 2), (2.61, 0), (3.5, 0)])
def test_taylor_extra_zeros_are_zeros_and_spurious(n, count):
    # 1 + a2 x + a3 x**2 has real roots iff a2**2 >= 4 a3, i.e. (n - 1)(13 - 5 n) >= 0:
    # extra zeros exist exactly for 1 < n <= 2.6 (a double root at n = 2.6).
    zeros = R.taylor_extra_zeros(n)
    assert zeros.size == count
    assert np.allclose(R.restoring_force(zeros, n, 'taylor'), 0.0, atol=1e-9)
    # The exact law has no zero other than 0: h is strictly increasing in contact, -1/n outside.
    assert np.all(np.abs(R.restoring_force(zeros, n)) > 1e-3)
    assert np.all(np.abs(zeros) > 1.0)   # outside the physically meaningful |x| < 1 region


def test_no_extra_zero_in_linear_limit():
    assert R.taylor_extra_zeros(1.0).size == 0


@pytest.mark.parametrize('n', [1.046, 1.653, 2.333])
def test_sdof_threshold_energy_argument(n):
    a = R.contact_loss_threshold_sdof(n)
    assert a == pytest.approx((n + 1.0) ** (1.0 / n) - 1.0, rel=1e-15)
    # At the threshold the rest energy equals the potential at the surface.
    assert R.restoring_potential(a, n) == pytest.approx(R.restoring_potential(-1.0, n), rel=1e-12)
    t = R.contact_loss_threshold_sdof(n, 'taylor')
    assert R.restoring_potential(t, n, 'taylor') == pytest.approx(
        R.restoring_potential(-1.0, n, 'taylor'), rel=1e-12)


def test_bad_model_and_n():
    with pytest.raises(ValueError, match="model = 'cubic' is not valid"):
        R.restoring_force(0.0, 2.0, 'cubic')
    with pytest.raises(ValueError, match='n = -1.0 is out of range'):
        R.taylor_extra_zeros(-1.0)
