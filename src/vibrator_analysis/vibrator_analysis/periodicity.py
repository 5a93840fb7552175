"""Period of a sequence of Poincare points: the smallest p with ``P[k + p] = P[k]`` to a tolerance.

Definition used everywhere in this package. For points ``P[0..N-1]`` (shape (N, d)) and a
candidate ``p``, the *return residual* is::

    e(p) = max_{0 <= k < N - p} || P[k + p] - P[k] ||_inf

and the *scale* is ``s = max_k || P[k] ||_inf`` (the size of the points, so that a period-1
orbit, whose section has no extent, is still judged relative to its own magnitude; pass
``scale`` explicitly to use another, e.g. the orbit's amplitude). The sequence has period
``p`` when ``e(p) <= atol + rtol * s``; the detected period is the smallest such ``p``
in ``1..max_period`` with at least ``p`` pairs (``N >= 2p``), and 0 when there is none
(chaos, a quasi-periodic orbit, a period above ``max_period`` or a transient that has not
decayed). Every pair is checked, not only the last, so a slowly
drifting transient is not mistaken for a periodic orbit.

Tolerances: the defaults ``rtol = 1e-6``, ``atol = 1e-10`` suit fixed-step RK4 with >= 100
steps per period, whose round-off floor on a settled orbit is near 1e-12 of its scale;
studies that stop early should use ``rtol`` well above their convergence level.

References
----------
.. [1] T. S. Parker, L. O. Chua, *Practical Numerical Algorithms for Chaotic Systems*,
       Springer 1989, Ch. 6 (Poincare maps and period-k points).
"""
import numpy as np

DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-10
DEFAULT_MAX_PERIOD = 32


def _check_tols(rtol, atol, max_period):
    for name, val in (('rtol', rtol), ('atol', atol)):
        if not (np.isfinite(val) and val >= 0.0):
            raise ValueError(f'{name} = {val!r} is out of range: must be finite and >= 0')
    if rtol == 0.0 and atol == 0.0:
        raise ValueError('rtol = atol = 0: at least one tolerance must be > 0')
    if not isinstance(max_period, (int, np.integer)) or max_period < 1:
        raise ValueError(f'max_period = {max_period!r} is out of range: must be an integer >= 1')


def return_residuals(points, max_period=DEFAULT_MAX_PERIOD):
    """Return residuals ``e(p)`` for ``p = 1..max_period`` and the scale ``s`` of the set.

    Parameters
    ----------
    points : array_like, shape (..., N, d) or (..., N)
        Poincare points (a batch over the leading axes). A 1-D sequence per batch item is
        treated as ``d = 1``.
    max_period : int
        Largest period tested.

    Returns
    -------
    residuals : ndarray, shape (..., max_period)
        ``e(p)``; NaN where ``N < 2p`` or where a point is not finite.
    scale : ndarray, shape (...)
        ``max_k ||P[k]||_inf`` (NaN if the set has non-finite points).
    """
    P = np.asarray(points, dtype=float)
    if P.ndim < 1:
        raise ValueError(f'points has shape {P.shape}: must have at least one axis')
    if P.ndim == 1:
        P = P[:, None]
    N = P.shape[-2]
    res = np.full(P.shape[:-2] + (max_period,), np.nan)
    for p in range(1, max_period + 1):
        if N < 2 * p:
            break
        diff = np.abs(P[..., p:, :] - P[..., :-p, :])
        res[..., p - 1] = np.max(diff, axis=(-2, -1))
    # A non-finite point (failed trajectory) makes max() NaN already: nothing to do.
    scale = np.max(np.abs(P), axis=(-2, -1))
    return res, scale


def detect_period(points, *, max_period=DEFAULT_MAX_PERIOD, rtol=DEFAULT_RTOL,
                  atol=DEFAULT_ATOL, scale=None):
    """Smallest ``p`` with the Poincare points repeating every ``p`` to ``atol + rtol*scale``.

    Parameters
    ----------
    points : array_like, shape (..., N, d) or (N,)
        Poincare points after the transient, a batch over the leading axes.
    max_period : int
        Largest period tested (needs ``N >= 2 max_period`` to test all).
    rtol, atol : float
        Relative (to ``scale``) and absolute tolerances, >= 0, not both 0.
    scale : float or array_like, shape (...), optional
        Scale of the relative tolerance; default ``max_k ||P[k]||_inf`` per batch item.

    Returns
    -------
    period : ndarray of int, shape (...)
        Detected period, 0 where none is found (or where a point is not finite).

    Examples
    --------
    >>> int(detect_period(np.tile([0.1, 0.7, 0.4], 20)))
    3
    >>> int(detect_period(np.array([0.2, 0.5, 0.9, 0.3, 0.6, 0.1, 0.8])))
    0
    """
    _check_tols(rtol, atol, max_period)
    P = np.asarray(points, dtype=float)
    if P.ndim == 1:
        P = P[:, None]
    res, own_scale = return_residuals(P, max_period)
    scale = own_scale if scale is None else np.broadcast_to(np.asarray(scale, float),
                                                            own_scale.shape)
    tol = atol + rtol * np.where(np.isfinite(scale), scale, np.inf)
    ok = res <= tol[..., None]          # NaN residuals compare False
    first = np.argmax(ok, axis=-1)
    return np.where(np.any(ok, axis=-1), first + 1, 0).astype(int)[()]


def period_orbit(points, period):
    """The ``period`` distinct points of a period-``p`` sequence (the last ``p`` points).

    Parameters
    ----------
    points : array_like, shape (N, d)
    period : int
        >= 1 and <= N.

    Returns
    -------
    orbit : ndarray, shape (period, d)
    """
    P = np.asarray(points, dtype=float)
    if not isinstance(period, (int, np.integer)) or not 1 <= period <= P.shape[0]:
        raise ValueError(f'period = {period!r} is out of range: must be an integer in '
                         f'[1, {P.shape[0]}]')
    return P[-period:].copy()
