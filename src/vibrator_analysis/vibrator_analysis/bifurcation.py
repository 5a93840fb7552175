"""Orbit (bifurcation) diagrams: Poincare samples against a parameter, period and chaos per value.

Terms (as ChaosTools.jl): an **orbit diagram** is the set of stroboscopic Poincare samples of
the attractor reached at each value of a parameter; a *bifurcation diagram* in the strict
sense would also show unstable branches, which simulation cannot. The **transient** is the
number of drive periods discarded at each value before sampling.

Continuation (stated in every result):

* ``'up'``: values visited in increasing order, each seeded with the final state of the
  previous value (the state is carried: the diagram follows an attractor until it dies);
* ``'down'``: the same in decreasing order;
* ``'none'``: every value starts from ``x0`` (one fully vectorised batch; coexisting
  attractors are then sampled according to their basins, not their history).

Each value is classified by the period of its samples
(:func:`vibrator_analysis.periodicity.detect_period`) and, with enough samples, by the 0-1
test on one observable (:func:`vibrator_analysis.zero_one_test.zero_one_test`): colour by
period, flag chaos where ``K > 0.5`` and no period was found.

A two-parameter diagram (the paper's Fig. 11 over ``(Omega, Y)``) is the same call with one
parameter row per ``Y`` (see :func:`parameter_rows`): the rows advance together, each
continued in Omega.

References
----------
.. [1] G. Datseris, U. Parlitz, *Nonlinear Dynamics*, Springer 2022, Sec. 4.2; ChaosTools.jl
       ``orbitdiagram``.
"""
import dataclasses
import logging

import numpy as np

from .periodicity import detect_period
from .poincare import stroboscopic_section
from .zero_one_test import CHAOS_THRESHOLD, zero_one_test

logger = logging.getLogger(__name__)

CONTINUATIONS = ('up', 'down', 'none')
#: Fewest samples for which the 0-1 test is run.
MIN_SAMPLES_ZERO_ONE = 100


@dataclasses.dataclass
class OrbitDiagram:
    """Output of :func:`orbit_diagram`.

    Attributes
    ----------
    values : ndarray, shape (N,)
        Parameter values, in increasing order (whatever the continuation).
    column : int
        Parameter column varied.
    samples : ndarray, shape (B, N, n_samples, d)
        Poincare samples at drive phase ``phase``.
    period : ndarray of int, shape (B, N)
        Detected period (0: none up to ``max_period``).
    K : ndarray, shape (B, N)
        0-1 test statistic on ``observable`` where no period was detected; 0 where one was
        (a periodic orbit is regular by definition, and the test is skipped); NaN with fewer
        than 100 samples or non-finite samples.
    chaotic : ndarray of bool, shape (B, N)
        ``period == 0`` and ``K > 0.5``.
    continuation : str
    transient, steps_per_period : int
    phase : float
        Section phase [rad].
    period_rtol : float
        Tolerance of the period detection.
    """

    values: np.ndarray
    column: int
    samples: np.ndarray
    period: np.ndarray
    K: np.ndarray
    chaotic: np.ndarray
    continuation: str
    transient: int
    steps_per_period: int
    phase: float
    period_rtol: float


def parameter_rows(base, column, values):
    """Rows of ``base`` (shape (k,)) with ``column`` set to each of ``values``: shape (M, k)."""
    base = np.asarray(base, dtype=float)
    values = np.asarray(values, dtype=float)
    if base.ndim != 1 or not 0 <= column < base.size:
        raise ValueError(f'column = {column!r} is out of range for a parameter row of length '
                         f'{base.size}')
    rows = np.repeat(base[None], values.size, axis=0)
    rows[:, column] = values
    return rows


def classify_samples(samples, *, observable=0, max_period=32, rtol=1e-6, atol=1e-10):
    """Period, 0-1 statistic and chaos flag of sets of Poincare samples.

    Used for each value of an orbit diagram and, by the live analysis node, for the section
    of a stepped-sine dwell. Pass commensurate coordinates (the nondimensional ``x2, x2'``,
    not metres and metres per second): the period tolerance is relative to the largest
    component.

    Parameters
    ----------
    samples : array_like, shape (..., n, d)
        Poincare points after the transient.
    observable : int
        Component fed to the 0-1 test.
    max_period : int
    rtol, atol : float
        Tolerances of :func:`~vibrator_analysis.periodicity.detect_period`.

    Returns
    -------
    period : ndarray of int, shape (...)
        0 if none up to ``max_period``.
    K : ndarray, shape (...)
        0-1 statistic where no period was found and ``n >= 100``; 0 where a period was found
        (regular by definition, test skipped); NaN otherwise.
    chaotic : ndarray of bool, shape (...)
        ``period == 0`` and ``K > 0.5``.
    """
    P = np.asarray(samples, dtype=float)
    if P.ndim < 2:
        raise ValueError(f'samples has shape {P.shape}: must be (..., n, d)')
    period = np.asarray(detect_period(P, max_period=max_period, rtol=rtol, atol=atol))
    period = period.reshape(P.shape[:-2])
    K = np.full(P.shape[:-2], np.nan)
    for idx in np.ndindex(*P.shape[:-2]):
        phi = P[idx][:, observable]
        if period[idx] > 0:
            K[idx] = 0.0
        elif phi.size >= MIN_SAMPLES_ZERO_ONE and np.all(np.isfinite(phi)):
            K[idx] = zero_one_test(phi).K
    chaotic = (period == 0) & (K > CHAOS_THRESHOLD)
    return period[()], K[()], chaotic[()]


def _sample(integrate, pars, x, transient, n_samples, spp, phase):
    """Discard ``transient`` periods, then return (samples (B, n, d), final state (B, d))."""
    if transient:
        strobe, _ = integrate(pars, x, transient, spp, False)
        x = strobe[:, -1]
        bad = ~np.all(np.isfinite(x), axis=1)
        if np.any(bad):
            x = np.where(bad[:, None], 0.0, x)
    else:
        bad = np.zeros(x.shape[0], dtype=bool)
    on_grid = abs(phase % (2.0 * np.pi)) < 1e-12
    if on_grid:
        strobe, _ = integrate(pars, x, n_samples, spp, False)
        samples = strobe[:, 1:]
        end = strobe[:, -1]
    else:
        # One extra period so that the four-point stencil of the last sample exists.
        strobe, full = integrate(pars, x, n_samples + 1, spp, True)
        samples = stroboscopic_section(full, spp, phase)[:, :n_samples]
        end = strobe[:, -2]
    samples = np.where(bad[:, None, None], np.nan, samples)
    return samples, end


def orbit_diagram(integrate, pars, values, x0, *, column=0, transient=300, n_samples=128,
                  steps_per_period=200, phase=0.0, continuation='up', observable=0,
                  max_period=32, period_rtol=1e-6, progress=None):
    """Poincare samples versus one parameter, with the continuation stated.

    Parameters
    ----------
    integrate : callable
        Periodic integrator (:mod:`vibrator_analysis.forced_rk4` protocol).
    pars : array_like, shape (B, k) or (k,)
        Base parameter rows; ``column`` is replaced by each value.
    values : array_like, shape (N,)
        Parameter values (any order; sorted internally), finite.
    x0 : array_like, shape (B, d) or (d,)
        Initial state (of the first value visited, or of every value for ``'none'``).
    column : int
        Parameter column varied (0 = Omega).
    transient : int
        Periods discarded at each value, >= 0.
    n_samples : int
        Poincare samples kept per value, >= 2.
    steps_per_period : int
    phase : float
        Section phase [rad] of the drive.
    continuation : {'up', 'down', 'none'}
    observable : int
        State component for the 0-1 test.
    max_period : int
        Largest period detected.
    period_rtol : float
        Relative tolerance of the period detection.
    progress : callable, optional
        ``progress(done, total)`` after each value.

    Returns
    -------
    OrbitDiagram
    """
    if continuation not in CONTINUATIONS:
        raise ValueError(f'continuation = {continuation!r} is not valid: must be one of '
                         f'{CONTINUATIONS}')
    for name, val, low in (('transient', transient, 0), ('n_samples', n_samples, 2)):
        if not isinstance(val, (int, np.integer)) or val < low:
            raise ValueError(f'{name} = {val!r} is out of range: must be an integer >= {low}')
    pars = np.array(np.atleast_2d(np.asarray(pars, dtype=float)))
    values = np.sort(np.asarray(values, dtype=float).ravel())
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError('values must be a non-empty array of finite numbers')
    if not 0 <= column < pars.shape[1]:
        raise ValueError(f'column = {column!r} is out of range: must be in [0, {pars.shape[1]})')
    B, N = pars.shape[0], values.size
    x0 = np.asarray(x0, dtype=float)
    x0 = np.array(np.broadcast_to(x0, (B, x0.shape[-1])))
    d = x0.shape[1]
    samples = np.empty((B, N, n_samples, d))
    if continuation == 'none':
        rows = np.repeat(pars, N, axis=0)                       # row b*N + i
        rows[:, column] = np.tile(values, B)
        s, _ = _sample(integrate, rows, np.repeat(x0, N, axis=0), transient, n_samples,
                       steps_per_period, phase)
        samples[:] = s.reshape(B, N, n_samples, d)
        if progress is not None:
            progress(N, N)
    else:
        order = np.arange(N) if continuation == 'up' else np.arange(N)[::-1]
        x = x0.copy()
        for done, i in enumerate(order, 1):
            p = pars.copy()
            p[:, column] = values[i]
            s, end = _sample(integrate, p, x, transient, n_samples, steps_per_period, phase)
            samples[:, i] = s
            ok = np.all(np.isfinite(end), axis=1)
            x = np.where(ok[:, None], end, x)
            if progress is not None:
                progress(done, N)
    period, K, chaotic = classify_samples(samples, observable=observable, max_period=max_period,
                                          rtol=period_rtol)
    return OrbitDiagram(values=values, column=column, samples=samples, period=period, K=K,
                        chaotic=chaotic, continuation=continuation, transient=transient,
                        steps_per_period=steps_per_period, phase=float(phase),
                        period_rtol=period_rtol)
