"""Steady-state frequency response and jumps against the Duffing harmonic-balance solution."""
import numpy as np
import pytest

from analysis_systems import duffing_rhs, hb_amplitudes, hb_folds
from vibrator_analysis.forced_rk4 import rk4_periodic_integrator
from vibrator_analysis.frequency_response import (SettleOptions, contact_loss_fraction, measure,
                                                  settle, stepped_frequency_response)
from vibrator_analysis.jumps import find_jumps, hysteresis_intervals

SPP = 64
INTEG = rk4_periodic_integrator(duffing_rhs)


def _sweep(zeta, beta, F, omegas):
    return stepped_frequency_response(INTEG, [1.0, zeta, beta, F], omegas, [0.0, 0.0],
                                      coords=(0,), steps_per_period=SPP)


@pytest.fixture(scope='module')
def hardening():
    # Weakly nonlinear: beta a**2 <= 0.2 on the response (peak a ~ 1.4), so first-order
    # harmonic balance is accurate to O(beta**2 a**4) ~ 4e-3 in frequency.
    zeta, beta, F = 0.02, 0.1, 0.06
    fr = _sweep(zeta, beta, F, np.arange(0.95, 1.15001, 0.01))
    return (zeta, beta, F), fr, find_jumps(INTEG, fr, omega_tol=1e-4)


def test_hardening_jumps_match_harmonic_balance_folds(hardening):
    (zeta, beta, F), fr, js = hardening
    lo, hi = hb_folds(zeta, beta, F, 0.9, 1.2)
    # Up sweep: falls off the upper branch at the high fold; down sweep: jumps up at the low.
    assert abs(js.omega_up_sweep - hi) < 1e-2
    assert abs(js.omega_down_sweep - lo) < 1e-2
    assert abs(js.hysteresis_width - (hi - lo)) < 1e-2
    assert js.bending == 'hardening'
    assert js.omega_jump_down == js.omega_up_sweep and js.omega_jump_up == js.omega_down_sweep
    for j in js.jumps:
        assert abs(j.bracket[1] - j.bracket[0]) <= 1e-4


def test_branch_amplitudes_match_harmonic_balance(hardening):
    (zeta, beta, F), fr, _ = hardening
    for i, w in enumerate(fr.omega):
        a = hb_amplitudes(w, zeta, beta, F)
        up, down = fr.up.first_harmonic[0, i, 0], fr.down.first_harmonic[0, i, 0]
        # each measured amplitude is one of the HB solutions (largest or smallest)
        for amp in (up, down):
            assert np.min(np.abs(a - amp)) < 0.02 * a.max()
    assert fr.up.settled.all() and fr.down.settled.all()
    np.testing.assert_array_equal(fr.up.period, 1)


def test_softening_duffing_bends_left():
    zeta, beta, F = 0.02, -0.1, 0.06
    fr = _sweep(zeta, beta, F, np.arange(0.85, 1.05001, 0.01))
    js = find_jumps(INTEG, fr, omega_tol=1e-4)
    lo, hi = hb_folds(zeta, beta, F, 0.7, 1.2)
    assert js.bending == 'softening'
    # Softening: the up sweep jumps UP at the high fold, the down sweep DOWN at the low one.
    assert abs(js.omega_jump_up - hi) < 1e-2 and abs(js.omega_jump_down - lo) < 1e-2
    assert js.omega_up_sweep > js.omega_down_sweep


def test_linear_limit_has_no_jump_and_the_exact_amplitude():
    zeta, F = 0.05, 0.1
    om = np.linspace(0.8, 1.2, 9)
    fr = _sweep(zeta, 0.0, F, om)
    exact = F / np.sqrt((1 - om ** 2) ** 2 + (2 * zeta * om) ** 2)
    np.testing.assert_allclose(fr.up.first_harmonic[0, :, 0], exact, rtol=1e-5)
    # Sampled peaks: the relative error of half peak-to-peak is <= 1 - cos(pi/SPP) = 1.2e-3.
    np.testing.assert_allclose(fr.up.half_pp[0, :, 0], exact, rtol=1 - np.cos(np.pi / SPP))
    assert hysteresis_intervals(fr) == []
    assert find_jumps(INTEG, fr).bending == 'none'


def test_settle_reports_unsettled_when_too_short():
    pars = np.array([[1.0, 0.001, 0.0, 0.1]])          # nearly undamped linear resonance
    opt = SettleOptions(min_periods=0, chunk_periods=32, max_periods=64)
    s = settle(INTEG, pars, np.zeros((1, 2)), steps_per_period=SPP, options=opt)
    assert not s.settled[0] and s.periods_used[0] == 64


def test_contact_loss_fraction_of_a_cosine():
    # cos t < -1/2 on (2 pi/3, 4 pi/3): one third of each period.
    spp = 90
    t = 2 * np.pi * np.arange(4 * spp + 1) / spp
    frac = contact_loss_fraction(np.cos(t), -0.5, spp)
    np.testing.assert_allclose(frac, 1.0 / 3.0, atol=1e-3)
    assert contact_loss_fraction(np.cos(t), -2.0, spp).max() == 0.0


def test_measure_loss_on_duffing():
    pars = np.array([[1.0, 0.05, 0.0, 0.1]])
    x = np.array([[0.0, 1.0]])      # amplitude 1 steady state of x'' + 0.1 x' + x = 0.1 cos t
    m = measure(INTEG, pars, x, steps_per_period=SPP, periods=8, coords=(0,), loss_coord=0,
                loss_level=-0.5)
    np.testing.assert_allclose(m.half_pp[0, 0], 1.0, rtol=2e-3)
    np.testing.assert_allclose(m.loss_fraction[0], 1.0 / 3.0, atol=2e-3)


def test_validation():
    with pytest.raises(ValueError, match='increasing'):
        _sweep(0.02, 0.1, 0.06, np.array([1.0, 0.9]))
    with pytest.raises(ValueError, match='chunk_periods'):
        SettleOptions(chunk_periods=8, max_period=16)
