"""Linear limit n = 1: natural frequencies and forced response against the linear 2-DOF theory."""
import numpy as np
import pytest

from vibrator_analysis import free_vibration as fv
from vibrator_sim.dynamics import params as P
from vibrator_sim.dynamics.batch import integrate_batch
from vibrator_sim.dynamics.equations import linear_frequency_response
from vibrator_sim.dynamics.stepper import COL_Z1, COL_Z2, RealTimeStepper


@pytest.mark.parametrize('model', ['exact', 'linear'])
def test_natural_frequencies_equal_eigenfrequencies(field_nd, model):
    # n = 1: the exact law is linear while in contact (A = 0.3 keeps contact).
    u, r = field_nd.u, field_nd.r
    steps = 128
    res = integrate_batch(dict(Omega=1.0, Y=0.0, n=1.0, xi1=0.0, xi2=0.0, u=u, r=r),
                          [0.0, 0.0, 0.3, 0.0], fv.DEFAULT_PERIODS, steps, record='full',
                          model=model)
    assert res.min_x2[0] > -1.0
    f = fv.natural_frequencies(res.full[0], 2 * np.pi / steps, u=u, r=r)
    w1, w2 = P.linear_eigenfrequencies(u, r)
    assert f['w1'] == pytest.approx(w1, rel=1e-6)
    assert f['w2'] == pytest.approx(w2, rel=1e-6)
    # The independent zero-crossing estimate agrees to its own (coarser) accuracy.
    assert f['w1_zc'] == pytest.approx(w1, rel=1e-4)
    assert f['w2_zc'] == pytest.approx(w2, rel=1e-6)


def _amplitudes(record, Omega, steps, periods_used):
    """Complex amplitude X with x = Im(X exp(i Omega tau)), from whole periods of samples."""
    seg = record[-periods_used * steps - 1:-1]
    k = np.arange(seg.shape[0])
    phase = 2 * np.pi * k / steps  # Omega tau on the step grid (tau = 0 at a period start)
    # x = Im(X e^{i phase}) = Re(X) sin + Im(X) cos  ->  X = 2 mean(x (sin + i cos))
    return 2.0 * np.mean(seg * (np.sin(phase) + 1j * np.cos(phase))[:, None], axis=0)


def _steady_state(X, Om):
    """State at tau = 0 of x = Im(X exp(i Omega tau)): x = Im X, x' = Omega Re X."""
    X = np.atleast_2d(X)
    Om = np.atleast_1d(Om)
    return np.stack([X[:, 0].imag, Om * X[:, 0].real, X[:, 1].imag, Om * X[:, 1].real], axis=1)


def test_forced_amplitude_equals_frequency_response(field_nd):
    nd = field_nd.replace(n=1.0, Y=0.05)  # small drive: x2 stays far from -1
    Om = np.array([0.3, 0.8, 1.0, 1.4])
    steps, periods = 256, 200
    X = linear_frequency_response(Om, u=nd.u, n=nd.n, xi1=nd.xi1, xi2=nd.xi2, r=nd.r, Y=nd.Y)
    # Start on the analytic steady state: the overdamped slow mode (xi1**2 > r) decays only
    # as exp(-0.0035 tau), so a start from rest would need ~5000 tau of transient. If the
    # integrated dynamics differed from the linear theory, the orbit would drift off it.
    x0 = _steady_state(X, Om)
    res = integrate_batch(dict(Omega=Om, Y=nd.Y, n=nd.n, xi1=nd.xi1, xi2=nd.xi2, u=nd.u,
                               r=nd.r), x0, periods, steps, record='full')
    assert np.all(res.min_x2 > -1.0)
    for b in range(Om.size):
        got = _amplitudes(res.full[b][:, [0, 2]], Om[b], steps, 10)
        assert np.abs(got) == pytest.approx(np.abs(X[b]), rel=1e-4)


def test_stepper_forced_amplitude_equals_frequency_response(field_nd):
    # Dimensional stepper at its default rate with a sampled drive (first-order hold).
    nd = field_nd.replace(n=1.0, Y=0.05)
    p = P.to_dimensional(nd, m2=1000.0, Ft=2.0e5)
    zs2 = p.zs2
    Om = 0.8
    w = Om * nd.omega_s
    rate = 10000.0
    X = linear_frequency_response(Om, u=nd.u, n=nd.n, xi1=nd.xi1, xi2=nd.xi2, r=nd.r, Y=nd.Y)[0]
    st = RealTimeStepper(p, rate_hz=rate)
    x0 = _steady_state(X, Om)[0]
    st.reset(x0 * np.array([zs2, zs2 * nd.omega_s, zs2, zs2 * nd.omega_s]),
             drive=[p.F * np.sin(-w / rate), 0.0])
    t = np.arange(1, int(rate * 1.5) + 1) / rate
    out = st.advance(p.F * np.sin(w * t))
    last = t > 1.0  # the last 0.5 s, 16 drive periods
    tt = t[last]
    for col, Xj in ((COL_Z1, X[0]), (COL_Z2, X[1])):
        # Least-squares fit of a sin + b cos on the tail.
        M = np.stack([np.sin(w * tt), np.cos(w * tt)], axis=1)
        coef, *_ = np.linalg.lstsq(M, out[last, col] / zs2, rcond=None)
        assert np.hypot(*coef) == pytest.approx(abs(Xj), rel=1e-4)
