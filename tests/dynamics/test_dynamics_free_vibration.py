"""Free vibration (paper Eq. 8): contact-keeping thresholds and the Taylor cubic's extra zeros."""

import numpy as np
import pytest

from vibrator_analysis import free_vibration as fv
from vibrator_sim.dynamics import restoring as R
from vibrator_sim.dynamics.batch import STATUS_DIVERGED, STATUS_OK, integrate_batch

PERIODS, STEPS = 60, 64   # short records: the thresholds only need a few fast periods here


@pytest.mark.parametrize('n', [1.046, 1.653, 2.333])
def test_bisection_matches_closed_form_as_coupling_vanishes(n, field_nd):
    # u r -> 0 decouples the baseplate: the SDOF energy argument gives (n+1)**(1/n) - 1.
    tol = 1e-4
    rng = fv.contact_keeping_range(n=n, u=field_nd.u, r=1e-12, model='exact', tol=tol,
                                   periods=PERIODS, steps=STEPS)
    closed = (n + 1.0) ** (1.0 / n) - 1.0
    # The bisection returns the last point that keeps contact: within tol below the threshold.
    assert closed - tol - 1e-6 <= rng['A_max'] <= closed + 1e-6
    # And the lower end of the SDOF range is the surface itself.
    assert rng['A_min'] == pytest.approx(-1.0, abs=tol + 1e-6)


@pytest.mark.parametrize('n', [1.653, 2.333])
def test_coupled_threshold_respects_energy_bound(n, field_nd):
    # Contact can only be lost if E = u r A**2/2 + V(A) reaches V(-1) (Eq. 8's energy).
    u, r = field_nd.u, field_nd.r
    rng = fv.contact_keeping_range(n=n, u=u, r=r, model='exact', tol=1e-4, periods=PERIODS,
                                   steps=STEPS)
    from scipy.optimize import brentq
    level = R.restoring_potential(-1.0, n)
    bound = brentq(lambda a: 0.5 * u * r * a * a + R.restoring_potential(a, n) - level, 0.0, 2.0)
    assert rng['A_max'] >= bound - 1e-4
    assert rng['A_max'] <= R.contact_loss_threshold_sdof(n) + 1e-4


def test_taylor_trajectory_over_the_lower_hump_is_trapped_in_spurious_well(field_nd):
    # n = 2.333: extra zeros at -1.90 (potential maximum) and -7.11 (spurious centre).
    n = 2.333
    saddle, centre = R.taylor_extra_zeros(n)[::-1]
    assert saddle > centre
    a = -2.5
    assert R.restoring_potential(a, n, 'taylor') < R.restoring_potential(saddle, n, 'taylor')
    kw = dict(Omega=1.0, Y=0.0, n=n, xi1=0.0, xi2=0.0, u=field_nd.u, r=field_nd.r)
    ta = integrate_batch(kw, [0.0, 0.0, a, 0.0], 40, 64, model='taylor', record='full')
    ex = integrate_batch(kw, [0.0, 0.0, a, 0.0], 40, 64, model='exact', record='full')
    x2t = ta.full[0, :, 2]
    assert ta.status[0] == STATUS_OK and np.max(x2t) < saddle  # never comes back to the ground
    assert np.min(x2t) < centre < np.max(x2t)                   # circles the spurious centre
    assert np.max(ex.full[0, :, 2]) > 0.0                        # the exact plate lands


def test_taylor_trajectory_over_the_hump_escapes():
    # 1 < n < 2: a3 < 0 and both extra zeros are potential maxima; above them it runs away.
    n = 1.653
    lower, upper = R.taylor_extra_zeros(n)
    a = lower - 0.5
    res = integrate_batch(dict(Omega=1.0, Y=0.0, n=n, xi1=0.0, xi2=0.0, u=3.0, r=0.0),
                          [0.0, 0.0, a, 0.0], 20, 64, model='taylor')
    assert res.status[0] == STATUS_DIVERGED and res.min_x2[0] == -np.inf
    assert np.isnan(res.strobe[0, -1]).all()


def test_frequency_sweep_reduces_second_frequency_only(field_nd):
    u, r = field_nd.u, field_nd.r
    sw = fv.frequency_sweep([0.05, 0.6], n=2.333, u=u, r=r, model='exact', periods=240,
                            steps=64)
    from vibrator_sim.dynamics.params import linear_eigenfrequencies
    w1, w2 = linear_eigenfrequencies(u, r)
    # Small amplitude: the linear frequencies; large amplitude: softening of w2 (n > 1
    # softens the contact on the lifting side more than it stiffens it on the pressing side).
    assert sw['w2'][0] == pytest.approx(w2, rel=2e-3)
    assert sw['w2'][1] < 0.97 * w2
    assert np.all(np.abs(sw['w1'] - w1) < 2e-3 * w1)
    assert np.allclose(sw['w2'], sw['w2_zc'], rtol=1e-4)
