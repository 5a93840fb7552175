"""Power spectra, harmonic amplitudes, and the period read off the subharmonic lines.

A steady forced response of period ``p T`` (``T = 2 pi/Omega`` the drive period) has spectral
lines only at multiples of ``Omega/p``: subharmonics ``Omega/p, 2 Omega/p, ...`` reveal
period-``p``, a broadband floor reveals chaos. With a record of exactly ``M`` drive periods
sampled ``s`` times per period and a rectangular window, every line ``j Omega/p`` falls on
the DFT bin ``j M/p`` (when ``p`` divides ``M``): no leakage, so the *spectral period* test is
sharp. Its definition: the smallest ``p`` dividing ``M`` whose off-grid power (bins that are
not multiples of ``M/p``, DC excluded) is below ``threshold`` times the total AC power.

References
----------
.. [1] A. H. Nayfeh, B. Balachandran, *Applied Nonlinear Dynamics*, Wiley 1995, Sec. 5.8
       (spectra of periodic, quasi-periodic and chaotic responses).
.. [2] F. J. Harris, "On the use of windows for harmonic analysis with the discrete Fourier
       transform", Proc. IEEE 66 (1978) 51-83.
"""
import numpy as np
import scipy.signal

DEFAULT_SPECTRAL_THRESHOLD = 1e-6


def power_spectrum(x, dt, *, window='hann', detrend='constant'):
    """One-sided power spectral density of a uniformly sampled record (one segment).

    Parameters
    ----------
    x : array_like, shape (N,) or (..., N)
        Record(s), N >= 8, finite.
    dt : float
        Sample spacing [time unit], > 0.
    window : str
        A :func:`scipy.signal.get_window` name; ``'boxcar'`` for exact-period records.
    detrend : str or False
        As :func:`scipy.signal.periodogram`.

    Returns
    -------
    freq : ndarray, shape (N//2 + 1,)
        Frequencies [cycles per time unit]; multiply by ``2 pi`` for angular frequency.
    psd : ndarray, shape (..., N//2 + 1)
        Power spectral density [x**2 per (cycle/time unit)].
    """
    x = np.asarray(x, dtype=float)
    if x.shape[-1] < 8 or not np.all(np.isfinite(x)):
        raise ValueError(f'x has shape {x.shape}: must be finite with >= 8 samples')
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f'dt = {dt!r} is out of range: must be finite and > 0')
    return scipy.signal.periodogram(x, fs=1.0 / dt, window=window, detrend=detrend,
                                    scaling='density', axis=-1)


def harmonic_amplitudes(x, steps_per_period, orders=(1,)):
    """Amplitudes of the drive harmonics ``m Omega`` of a record of whole drive periods.

    Parameters
    ----------
    x : array_like, shape (..., M*steps_per_period)
        Record over exactly ``M`` drive periods (the first sample of each period included,
        the closing sample excluded).
    steps_per_period : int
    orders : sequence of int
        Harmonic orders ``m >= 1`` (in units of the drive frequency).

    Returns
    -------
    amp : ndarray, shape (..., len(orders))
        ``|X_m|`` with ``x ~ sum_m |X_m| cos(m Omega t + phase_m)``; exact for a periodic
        record (rectangular window on whole periods).
    """
    x = np.asarray(x, dtype=float)
    L = x.shape[-1]
    if L % steps_per_period or L == 0:
        raise ValueError(f'record length {L} is not a positive multiple of steps_per_period '
                         f'= {steps_per_period}')
    M = L // steps_per_period
    X = np.fft.rfft(x, axis=-1)
    idx = np.array([m * M for m in orders])
    if np.any(idx < 1) or np.any(idx >= X.shape[-1]):
        raise ValueError(f'orders = {orders!r} are out of range for {steps_per_period} steps '
                         'per period: must be >= 1 and below the Nyquist order')
    return 2.0 * np.abs(X[..., idx]) / L


def spectral_period(x, steps_per_period, *, max_period=16, threshold=DEFAULT_SPECTRAL_THRESHOLD):
    """Period (in drive periods) read from the subharmonic lines of a whole-period record.

    Parameters
    ----------
    x : array_like, shape (M*steps_per_period,)
        Steady record over ``M`` drive periods (closing sample excluded). Periods ``p`` that
        do not divide ``M`` are not tested: use ``M`` a multiple of ``lcm(1..max_period)`` or
        a power of 2 for period-doubling.
    steps_per_period : int
    max_period : int
    threshold : float
        Largest off-grid power fraction accepted, in (0, 1).

    Returns
    -------
    period : int
        Smallest admissible ``p``; 0 if none (broadband: chaos, quasi-periodicity, or a
        transient still in the record).
    offgrid : dict
        ``{p: off-grid power fraction}`` for every tested ``p``.
    """
    x = np.asarray(x, dtype=float)
    if not 0.0 < threshold < 1.0:
        raise ValueError(f'threshold = {threshold!r} is out of range: must be in (0, 1)')
    L = x.size
    if L % steps_per_period or L == 0:
        raise ValueError(f'record length {L} is not a positive multiple of steps_per_period '
                         f'= {steps_per_period}')
    if not np.all(np.isfinite(x)):
        return 0, {}
    M = L // steps_per_period
    P = np.abs(np.fft.rfft(x - x.mean())) ** 2
    # Two-sided power: interior bins count twice; DC is removed.
    weight = np.full(P.size, 2.0)
    weight[0] = 0.0
    if L % 2 == 0:
        weight[-1] = 1.0
    Pw = P * weight
    total = Pw.sum()
    offgrid = {}
    if total == 0.0:
        return 1, {1: 0.0}
    bins = np.arange(P.size)
    for p in range(1, max_period + 1):
        if M % p:
            continue
        on = bins % (M // p) == 0
        offgrid[p] = float(Pw[~on].sum() / total)
        if offgrid[p] < threshold:
            return p, offgrid
    return 0, offgrid


def subharmonic_lines(x, steps_per_period, period):
    """Amplitudes of the lines ``j Omega/period``, ``j = 1..period``, of a whole-period record.

    Parameters
    ----------
    x : array_like, shape (M*steps_per_period,)
        ``period`` must divide ``M``.
    steps_per_period, period : int

    Returns
    -------
    amp : ndarray, shape (period,)
        ``amp[j-1]`` is the amplitude at ``j Omega/period``; ``amp[-1]`` is the drive line.
    """
    x = np.asarray(x, dtype=float)
    M = x.size // steps_per_period
    if x.size % steps_per_period or M % period:
        raise ValueError(f'period = {period} must divide the number of whole periods M = {M}')
    X = np.fft.rfft(x)
    idx = np.arange(1, period + 1) * (M // period)
    return 2.0 * np.abs(X[idx]) / x.size
