"""Poincare sections of sampled trajectories: stroboscopic (at a drive phase) and on a hyperplane.

Terms:

* **Stroboscopic section** at phase ``phi``: the states at the times where the drive phase
  equals ``phi`` modulo ``2 pi``. For a drive ``sin(Omega t + 0)`` started at phase 0 these
  are ``t_k = (phi + 2 pi k)/Omega``. ``phi = 0`` is the protocol's own strobe
  (:mod:`vibrator_analysis.forced_rk4`).
* **Hyperplane section** ``{y : a . y = c}`` with a *crossing direction*: ``+1`` keeps the
  crossings where ``g = a . y - c`` goes from negative to non-negative, ``-1`` the reverse,
  ``0`` both.

A section is built from three small steps (as scipy's event handling): detect the steps whose
end values of ``g`` change sign in the requested direction; find the root inside the step on a
dense cubic interpolant (cubic Hermite when the derivatives are given, else the cubic through
the four nearest samples), by bisection to machine precision in the step fraction; and
interpolate the state there on the same interpolant. Both interpolants are O(h**4) accurate,
matching RK4: the section points carry the integrator's accuracy, not the sampling's.
A grazing double crossing inside one step (g dips through 0 and back) is not detected.

References
----------
.. [1] E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I*,
       Sec. II.6 (dense output and event location).
.. [2] M. Henon, "On the numerical computation of Poincare maps", Physica D 5 (1982) 412.
"""
import collections

import numpy as np

#: Bisection iterations on the step fraction (2**-60 is below double precision).
BISECTION_ITERATIONS = 60


# ---------------------------------------------------------------------------------------------
# Stroboscopic sections


def strobe_index(phase, steps_per_period):
    """Fractional sample index of drive phase ``phase`` inside a period of ``steps_per_period``.

    Parameters
    ----------
    phase : float
        Drive phase [rad]; any real value, used modulo ``2 pi``.
    steps_per_period : int

    Returns
    -------
    s : float
        In ``[0, steps_per_period)``.
    """
    if not np.isfinite(phase):
        raise ValueError(f'phase = {phase!r} rad is out of range: must be finite')
    return (float(phase) % (2.0 * np.pi)) / (2.0 * np.pi) * steps_per_period


def _lagrange4(tn, yn, t):
    """Cubic through nodes ``tn`` (shape (..., 4)) with values ``yn`` (..., 4, d), at ``t``."""
    out = 0.0
    for i in range(4):
        li = np.ones_like(t)
        for j in range(4):
            if j != i:
                li = li * (t - tn[..., j]) / (tn[..., i] - tn[..., j])
        out = out + li[..., None] * yn[..., i, :]
    return out


def stroboscopic_section(full, steps_per_period, phase=0.0):
    """States at a fixed drive phase from a uniformly sampled record starting at phase 0.

    Parameters
    ----------
    full : array_like, shape (..., M*steps_per_period + 1, d)
        Record with ``steps_per_period`` samples per forcing period, sample 0 at drive phase 0
        (the ``full`` output of a periodic integrator; see :mod:`vibrator_analysis.forced_rk4`).
    steps_per_period : int
        Samples per forcing period, >= 4.
    phase : float
        Section phase ``phi`` [rad] of the drive (``Omega t`` modulo ``2 pi``).

    Returns
    -------
    section : ndarray, shape (..., K, d)
        States at ``t_k = (phi mod 2 pi + 2 pi k)/Omega``, ``k = 0..K-1``, for every ``k``
        whose interpolation stencil lies inside the record. On the sample grid (``phi`` a
        multiple of ``2 pi/steps_per_period``) the samples are returned exactly; otherwise
        the cubic through the four nearest samples is used.
    """
    Y = np.asarray(full, dtype=float)
    if not isinstance(steps_per_period, (int, np.integer)) or steps_per_period < 4:
        raise ValueError(f'steps_per_period = {steps_per_period!r} is out of range: must be an '
                         'integer >= 4')
    if Y.ndim < 2:
        raise ValueError(f'full has shape {Y.shape}: must be (..., N, d)')
    N = Y.shape[-2]
    s = strobe_index(phase, steps_per_period)
    i0 = int(np.floor(s + 1e-9))
    frac = s - i0
    if abs(frac) < 1e-9 or abs(frac - 1.0) < 1e-9:
        idx = np.arange(i0, N, steps_per_period)
        return Y[..., idx, :].copy()
    base = np.arange(i0, N, steps_per_period)
    base = base[(base - 1 >= 0) & (base + 2 <= N - 1)]
    nodes = base[:, None] + np.arange(-1, 3)[None, :]            # (K, 4)
    tn = np.broadcast_to(nodes.astype(float), Y.shape[:-2] + nodes.shape)
    yn = Y[..., nodes, :]                                        # (..., K, 4, d)
    t = np.broadcast_to(base + frac, Y.shape[:-2] + base.shape)
    return _lagrange4(tn, yn, t)


def strobe_times(omega, phase, t_start, t_end):
    """Times ``t_k = (phi + 2 pi k)/omega`` in ``[t_start, t_end]`` of a drive ``omega t``.

    Parameters
    ----------
    omega : float
        Drive angular frequency [rad per time unit], > 0.
    phase : float
        Section phase [rad].
    t_start, t_end : float
        Interval; ``t_end >= t_start``.

    Returns
    -------
    t : ndarray, shape (K,)
    """
    if not (np.isfinite(omega) and omega > 0.0):
        raise ValueError(f'omega = {omega!r} is out of range: must be finite and > 0')
    if not (np.isfinite(t_start) and np.isfinite(t_end) and t_end >= t_start):
        raise ValueError(f'[t_start, t_end] = [{t_start!r}, {t_end!r}] is not a finite '
                         'interval with t_end >= t_start')
    k0 = np.ceil((omega * t_start - phase) / (2.0 * np.pi) - 1e-12)
    k1 = np.floor((omega * t_end - phase) / (2.0 * np.pi) + 1e-12)
    k = np.arange(k0, k1 + 1)
    return (phase + 2.0 * np.pi * k) / omega


# ---------------------------------------------------------------------------------------------
# Hyperplane sections: detect, locate, interpolate


def detect_crossings(g, direction=1):
    """Steps ``i`` (between samples ``i`` and ``i + 1``) where ``g`` crosses 0 in ``direction``.

    Parameters
    ----------
    g : array_like, shape (N,)
        Section function at the samples.
    direction : {1, -1, 0}
        ``+1``: ``g[i] < 0 <= g[i+1]``; ``-1``: ``g[i] > 0 >= g[i+1]``; ``0``: either.

    Returns
    -------
    steps : ndarray of int, shape (K,)
    """
    if direction not in (1, -1, 0):
        raise ValueError(f'direction = {direction!r} is not valid: must be 1, -1 or 0')
    g = np.asarray(g, dtype=float)
    a, b = g[:-1], g[1:]
    up = (a < 0.0) & (b >= 0.0)
    down = (a > 0.0) & (b <= 0.0)
    mask = up if direction == 1 else down if direction == -1 else (up | down)
    return np.flatnonzero(mask)


def _hermite(theta, y0, y1, m0, m1):
    """Cubic Hermite on [0, 1]: values ``y0, y1``, slopes (already times the step) ``m0, m1``."""
    th = theta[..., None] if np.ndim(y0) > np.ndim(theta) else theta
    t2 = th * th
    t3 = t2 * th
    return ((2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * y1
            + (t3 - t2) * m1)


def _dense(t, y, dydt, steps):
    """A vectorised dense interpolant ``Y(theta)`` (theta in [0, 1]) on each step in ``steps``."""
    t0 = t[steps]
    h = t[steps + 1] - t0
    if dydt is not None:
        y0, y1 = y[steps], y[steps + 1]
        m0, m1 = h[:, None] * dydt[steps], h[:, None] * dydt[steps + 1]
        return lambda theta: _hermite(theta, y0, y1, m0, m1)
    N = t.size
    w = np.clip(steps - 1, 0, N - 4)
    nodes = w[:, None] + np.arange(4)[None, :]
    tn = t[nodes]
    yn = y[nodes]
    return lambda theta: _lagrange4(tn, yn, t0 + theta * h)


def locate_roots(gfun, ga, gb):
    """Bisection for the step fractions where ``gfun(theta)`` (shape (K,)) changes sign.

    Parameters
    ----------
    gfun : callable
        ``theta (K,) -> g (K,)`` on the dense interpolant.
    ga, gb : ndarray, shape (K,)
        Values at ``theta = 0`` and ``1`` (of opposite sign or zero at ``theta = 1``).

    Returns
    -------
    theta : ndarray, shape (K,)
        In [0, 1].
    """
    lo = np.zeros_like(ga)
    hi = np.ones_like(ga)
    neg_left = ga < 0.0
    for _ in range(BISECTION_ITERATIONS):
        mid = 0.5 * (lo + hi)
        gm = gfun(mid)
        same = (gm < 0.0) == neg_left
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    return 0.5 * (lo + hi)


def hyperplane_section(t, y, *, normal, offset=0.0, direction=1, dydt=None):
    """Crossings of a sampled trajectory with the hyperplane ``normal . y = offset``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing sample times.
    y : array_like, shape (N, d)
        States.
    normal : array_like, shape (d,)
        Hyperplane normal ``a`` (not all zero).
    offset : float
        ``c`` in ``a . y = c``.
    direction : {1, -1, 0}
        Crossing direction of ``g = a . y - c`` (see :func:`detect_crossings`).
    dydt : array_like, shape (N, d), optional
        Derivatives at the samples: if given, the cubic Hermite interpolant is used;
        otherwise the cubic through the four nearest samples (needs ``N >= 4``).

    Returns
    -------
    times : ndarray, shape (K,)
        Crossing times.
    points : ndarray, shape (K, d)
        States on the hyperplane (``a . point = c`` to round-off of the interpolant).

    Examples
    --------
    >>> t = np.linspace(0.0, 4 * np.pi, 201)
    >>> y = np.stack([np.cos(t), -np.sin(t)], axis=1)
    >>> times, pts = hyperplane_section(t, y, normal=[0.0, 1.0], direction=1)
    >>> np.round(times / np.pi, 6).tolist()     # -sin t rises through 0 at t = pi, 3 pi
    [1.0, 3.0]
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    a = np.asarray(normal, dtype=float)
    if t.ndim != 1 or y.ndim != 2 or y.shape[0] != t.size:
        raise ValueError(f't has shape {t.shape} and y {y.shape}: must be (N,) and (N, d)')
    if a.shape != (y.shape[1],) or not np.any(a != 0.0) or not np.all(np.isfinite(a)):
        raise ValueError(f'normal = {a!r} is not valid: must be finite, nonzero, shape '
                         f'({y.shape[1]},)')
    if not np.isfinite(offset):
        raise ValueError(f'offset = {offset!r} is out of range: must be finite')
    if np.any(np.diff(t) <= 0.0):
        raise ValueError('t must be strictly increasing')
    if dydt is None and t.size < 4:
        raise ValueError(f'N = {t.size} samples: need >= 4 without dydt')
    if dydt is not None:
        dydt = np.asarray(dydt, dtype=float)
        if dydt.shape != y.shape:
            raise ValueError(f'dydt has shape {dydt.shape}: must match y {y.shape}')
    g = y @ a - offset
    steps = detect_crossings(g, direction)
    if steps.size == 0:
        return np.empty(0), np.empty((0, y.shape[1]))
    Y = _dense(t, y, dydt, steps)
    theta = locate_roots(lambda th: Y(th) @ a - offset, g[steps], g[steps + 1])
    times = t[steps] + theta * (t[steps + 1] - t[steps])
    return times, Y(theta)


def phase_section(t, y, drive_phase, phase=0.0, *, dydt=None):
    """Stroboscopic section of a record with a measured (unwrapped) drive phase.

    This is the hyperplane section of the extended state ``(y, theta)`` on
    ``theta = phi + 2 pi k``, for records whose drive frequency is not constant or not known
    (for example a ROS stream carrying the drive phase per sample).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, strictly increasing.
    y : array_like, shape (N, d)
    drive_phase : array_like, shape (N,)
        Unwrapped drive phase [rad], non-decreasing.
    phase : float
        Section phase ``phi`` [rad].
    dydt : array_like, shape (N, d), optional
        As in :func:`hyperplane_section`.

    Returns
    -------
    times : ndarray, shape (K,)
    points : ndarray, shape (K, d)
    """
    th = np.asarray(drive_phase, dtype=float)
    t = np.asarray(t, dtype=float)
    if th.shape != t.shape:
        raise ValueError(f'drive_phase has shape {th.shape}: must match t {t.shape}')
    if np.any(np.diff(th) < 0.0):
        raise ValueError('drive_phase must be unwrapped and non-decreasing')
    # Shift so that the section is at multiples of 2 pi, then detect when floor() steps up.
    k = np.floor((th - phase) / (2.0 * np.pi))
    steps = np.flatnonzero(k[1:] > k[:-1])
    y = np.asarray(y, dtype=float)
    if steps.size == 0:
        return np.empty(0), np.empty((0, y.shape[1]))
    target = phase + 2.0 * np.pi * k[steps + 1]
    # The drive phase is smooth and nearly linear over a sample: linear inverse interpolation.
    frac = (target - th[steps]) / (th[steps + 1] - th[steps])
    Y = _dense(t, y, None if dydt is None else np.asarray(dydt, dtype=float), steps)
    return t[steps] + frac * (t[steps + 1] - t[steps]), Y(frac)


class PhaseSectionStream:
    """Incremental stroboscopic section of a stream of blocks with a measured drive phase.

    For the live analysis node during a stepped-sine dwell: feed blocks of samples
    ``(t, y, drive_phase)``; each call returns the section points completed in that block.
    The drive phase may be wrapped to ``[0, 2 pi)`` or ``(-pi, pi]`` (it is unwrapped here,
    which needs less than ``pi`` of phase per sample) or already unwrapped. The last three
    samples of a block are kept so that crossings near a block boundary use the same cubic
    interpolant as in one long record.

    Parameters
    ----------
    phase : float
        Section phase ``phi`` [rad].
    max_points : int
        Points kept in :attr:`points` (oldest dropped first), >= 1.

    Attributes
    ----------
    points : ndarray, shape (K, d)
        The last ``max_points`` section points.
    times : ndarray, shape (K,)
    """

    KEEP = 3

    def __init__(self, phase=0.0, *, max_points=1000):
        if not np.isfinite(phase):
            raise ValueError(f'phase = {phase!r} rad is out of range: must be finite')
        if not isinstance(max_points, (int, np.integer)) or max_points < 1:
            raise ValueError(f'max_points = {max_points!r} is out of range: must be an integer '
                             '>= 1')
        self.phase = float(phase)
        self.max_points = int(max_points)
        self.reset()

    def reset(self):
        """Forget the stream (a new dwell)."""
        self._tail = None          # (t, y, unwrapped phase) of the last KEEP samples
        self._last_time = -np.inf
        self._times = collections.deque(maxlen=self.max_points)
        self._points = collections.deque(maxlen=self.max_points)

    @property
    def points(self):
        return np.array(self._points) if self._points else np.empty((0, 0))

    @property
    def times(self):
        return np.array(self._times)

    def update(self, t, y, drive_phase):
        """Add a block; return ``(times, points)`` of the section points it completed.

        Parameters
        ----------
        t : array_like, shape (N,)
            Increasing times, continuing the previous block.
        y : array_like, shape (N, d)
            States (use commensurate, e.g. nondimensional, components).
        drive_phase : array_like, shape (N,)
            Drive phase [rad], wrapped or unwrapped.

        Returns
        -------
        times : ndarray, shape (K,)
        points : ndarray, shape (K, d)
        """
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        th = np.asarray(drive_phase, dtype=float)
        if y.ndim != 2 or y.shape[0] != t.size or th.shape != t.shape:
            raise ValueError(f't {t.shape}, y {y.shape} and drive_phase {th.shape} must be '
                             '(N,), (N, d) and (N,)')
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y)) and np.all(np.isfinite(th))):
            raise ValueError('t, y and drive_phase must be finite')
        if t.size == 0:
            return np.empty(0), np.empty((0, y.shape[1]))
        if self._tail is not None:
            t0, y0, th0 = self._tail
            if t[0] <= t0[-1]:
                raise ValueError('t must be strictly increasing across blocks')
            th = np.unwrap(np.concatenate([[th0[-1]], th]))[1:]
            t, y, th = (np.concatenate([t0, t]), np.concatenate([y0, y]),
                        np.concatenate([th0, th]))
        else:
            th = np.unwrap(th)
        self._tail = (t[-self.KEEP:], y[-self.KEEP:], th[-self.KEEP:])
        if t.size < 4:
            return np.empty(0), np.empty((0, y.shape[1]))
        times, pts = phase_section(t, y, th, self.phase)
        new = times > self._last_time
        times, pts = times[new], pts[new]
        if times.size:
            self._last_time = float(times[-1])
            self._times.extend(times.tolist())
            self._points.extend(list(pts))
        return times, pts
