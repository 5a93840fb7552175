"""Jumps seen on time-domain sweeps: correct side of the steady-state folds, and convergence."""
import numpy as np
import pytest

from analysis_systems import duffing_rhs, swept_duffing
from vibrator_analysis.forced_rk4 import rk4_periodic_integrator
from vibrator_analysis.frequency_response import stepped_frequency_response
from vibrator_analysis.jumps import find_jumps
from vibrator_analysis.sweep_envelope import SweepEnvelope, sweep_envelope

ZETA, BETA, F = 0.02, 0.1, 0.06
RATES = (3e-5, 1e-5, 3e-6)          # |dOmega/dt|, nondimensional


@pytest.fixture(scope='module')
def folds():
    integ = rk4_periodic_integrator(duffing_rhs)
    fr = stepped_frequency_response(integ, [1.0, ZETA, BETA, F], np.arange(0.95, 1.15001, 0.01),
                                    [0.0, 0.0], steps_per_period=64)
    js = find_jumps(integ, fr, omega_tol=1e-4)
    return js.omega_up_sweep, js.omega_down_sweep


def _jumps(w0, w1, rate, beta=BETA, zeta=ZETA):
    t, w, x = swept_duffing(zeta, beta, F, w0, w1, rate)
    _, _, jumps = sweep_envelope(t, w / (2 * np.pi), x, x)
    return [j for j in jumps if j.channel == 'z2']


def test_sweep_jumps_beyond_the_folds_and_approach_them_as_the_sweep_slows(folds):
    fold_up, fold_down = folds
    lag_up, lag_down = [], []
    for rate in RATES:
        up = _jumps(0.95, 1.15, rate)
        down = _jumps(1.15, 0.95, rate)
        assert len(up) == 1 and len(down) == 1
        assert up[0].sweep_direction == 'up' and up[0].jump_direction == 'down'   # hardening
        assert down[0].sweep_direction == 'down' and down[0].jump_direction == 'up'
        w_up, w_down = 2 * np.pi * up[0].frequency, 2 * np.pi * down[0].frequency
        assert w_up >= fold_up            # the up-sweep jump is at or above the fold
        assert w_down <= fold_down        # the down-sweep jump is at or below it
        lag_up.append(w_up - fold_up)
        lag_down.append(fold_down - w_down)
    assert lag_up[0] > lag_up[1] > lag_up[2] and lag_down[0] > lag_down[1] > lag_down[2]
    assert lag_up[-1] < 5e-3 and lag_down[-1] < 5e-3           # the steady-state limit
    # The frequency lag of a slow saddle-node passage scales like rate**(2/3) (Haberman 1979)
    # plus a part linear in the rate; the fitted exponent lies between.
    slope = np.polyfit(np.log(RATES), np.log(lag_up), 1)[0]
    assert 0.5 < slope < 1.0


def test_linear_resonance_and_heavy_damping_have_no_jump():
    assert _jumps(0.8, 1.2, 1e-5, beta=0.0) == []
    assert _jumps(1.2, 0.8, 1e-5, beta=0.0) == []
    # Heavily damped Duffing: the HB cubic has one real root everywhere, no fold.
    assert _jumps(0.8, 1.4, 1e-5, zeta=0.5) == []


def test_blocks_give_the_same_result_as_one_record():
    t, w, x = swept_duffing(ZETA, BETA, F, 0.95, 1.15, 3e-5)
    f = w / (2 * np.pi)
    whole = SweepEnvelope()
    whole.update(t, f, x, 2 * x)
    whole.finish()
    parts = SweepEnvelope()
    for s in np.array_split(np.arange(t.size), 37):
        parts.update(t[s], f[s], x[s], 2 * x[s])
    parts.finish()
    assert len(whole.points) == len(parts.points)
    np.testing.assert_allclose([p.amplitude['z2'] for p in parts.points],
                               [p.amplitude['z2'] for p in whole.points])
    assert [(j.channel, j.frequency) for j in parts.jumps] == \
        [(j.channel, j.frequency) for j in whole.jumps]
    assert {j.mass for j in whole.jumps} == {'reaction_mass', 'baseplate'}


def test_envelope_amplitude_and_loss_fraction():
    t = np.arange(0.0, 20.0, 0.001)
    f = np.full_like(t, 2.0)
    z = 0.7 * np.sin(2 * np.pi * 2.0 * t)
    contact = z > -0.35                 # out of contact below -A/2: one third of the time
    env = SweepEnvelope(cycles_per_point=2.0, extra_channels=('a2',))
    pts, _ = env.update(t, f, z, z, in_contact=contact, a2=-(4 * np.pi) ** 2 * z)
    assert len(pts) == 19
    np.testing.assert_allclose([p.amplitude['z1'] for p in pts], 0.7, rtol=1e-4)
    np.testing.assert_allclose([p.amplitude['a2'] for p in pts], 0.7 * (4 * np.pi) ** 2,
                               rtol=1e-4)
    np.testing.assert_allclose([p.loss_fraction for p in pts], 1 / 3, atol=2e-3)
    np.testing.assert_allclose([p.frequency for p in pts], 2.0)


def test_validation():
    with pytest.raises(ValueError, match='jump_ratio'):
        SweepEnvelope(jump_ratio=1.0)
    env = SweepEnvelope()
    env.update(np.arange(3.0), np.ones(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match='increasing'):
        env.update(np.arange(3.0), np.ones(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match='NaN'):
        SweepEnvelope().update(np.arange(3.0), np.ones(3), np.array([0, np.nan, 0]), np.zeros(3))


def test_undeclared_channel_is_rejected():
    with pytest.raises(ValueError, match='extra_channels'):
        SweepEnvelope().update(np.arange(3.0), np.ones(3), np.zeros(3), np.zeros(3),
                               a2=np.zeros(3))
