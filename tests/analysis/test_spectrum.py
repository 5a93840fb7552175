"""Spectra of constructed periodic signals and of a chaotic one."""
import numpy as np
import pytest

from analysis_systems import ueda_rhs
from vibrator_analysis.forced_rk4 import rk4_periodic_integrator
from vibrator_analysis.spectrum import (harmonic_amplitudes, power_spectrum, spectral_period,
                                        subharmonic_lines)

SPP = 64


def _signal(period, M=48, seed=0):
    """A period-``period`` signal (in drive periods T = 2 pi): random lines at j/period."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * np.arange(M * SPP) / SPP
    x = 0.3
    amps = rng.uniform(0.2, 1.0, 3 * period)
    phases = rng.uniform(0, 2 * np.pi, 3 * period)
    for j in range(1, 3 * period + 1):
        x = x + amps[j - 1] * np.cos(j * t / period + phases[j - 1])
    return x, amps


@pytest.mark.parametrize('k', [1, 2, 3, 4, 8])
def test_spectral_period_of_constructed_signals(k):
    x, _ = _signal(k)
    p, off = spectral_period(x, SPP, max_period=16)
    assert p == k
    assert off[k] < 1e-20


def test_subharmonic_line_amplitudes():
    x, amps = _signal(4)
    lines = subharmonic_lines(x, SPP, 4)
    np.testing.assert_allclose(lines, amps[:4], rtol=1e-10)


def test_harmonic_amplitudes_exact_on_whole_periods():
    t = 2 * np.pi * np.arange(10 * SPP) / SPP
    x = 1.5 * np.cos(t + 0.3) + 0.25 * np.sin(3 * t)
    np.testing.assert_allclose(harmonic_amplitudes(x, SPP, (1, 2, 3)), [1.5, 0.0, 0.25],
                               atol=1e-12)


def test_chaotic_ueda_is_broadband():
    integ = rk4_periodic_integrator(ueda_rhs)
    pars = np.array([[1.0, 0.05, 7.5]])
    strobe, _ = integ(pars, np.array([[2.5, 0.0]]), 200, SPP)
    _, full = integ(pars, strobe[:, -1], 48, SPP, True)
    x = full[0, :-1, 0]
    p, off = spectral_period(x, SPP, max_period=16)
    assert p == 0
    assert off[1] > 1e-2                      # far from a line spectrum


def test_power_spectrum_peak_and_parseval():
    dt = 0.01
    t = np.arange(4096) * dt
    x = np.sin(2 * np.pi * 5.0 * t)
    f, P = power_spectrum(x, dt, window='boxcar')
    assert abs(f[np.argmax(P)] - 5.0) < 1.0 / (4096 * dt)
    # Parseval: integral of the one-sided density = variance.
    assert abs(np.sum(P) * (f[1] - f[0]) - np.var(x)) < 1e-3 * np.var(x)
    with pytest.raises(ValueError, match='dt'):
        power_spectrum(x, -1.0)
