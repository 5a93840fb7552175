"""Compiled fixed-step kernels (numba) shared by the real-time stepper and the batch integrator.

Everything here works in the nondimensional form of paper Eq. 6/7 (see
:mod:`vibrator_sim.dynamics.equations` for the equations and the unilateral-ground convention).

Schemes on ``(x1, x1', x2, x2')``:

* :func:`step`: the classical 4-stage Runge-Kutta method (order 4), used by the real-time
  stepper and by default by the batch integrator;
* :func:`step_tableau`: any explicit tableau, used by the batch integrator with the order-8
  Dormand-Prince tableau (``method='rk8'``), with the crossing located to round-off.

Contact kink (exact model): the vector field switches at ``x2 = -1``. An RK4 step is first taken in
the mode of its start point. If its end point lies on the other side of the surface, the
crossing is located on the cubic Hermite interpolant of ``x2`` built from the end values and
slopes of the trial step (error O(h**4) in the crossing time) by bisection, and the step is
redone as two substeps, each in one mode. Each substep integrates a smooth field, so the
scheme keeps order 4 through contact loss and regain. A grazing excursion that leaves and
re-enters within one step is not seen; its effect is bounded by the step's O(h**2) excursion.

No function here allocates: states travel as scalar tuples, outputs go into caller arrays.

References
----------
.. [1] E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I*,
       Sec. II.1 (RK4) and II.6 (dense output, discontinuities).
"""
import math

import numba
import numpy as np

#: Drive kinds of :func:`drive_value`.
DRIVE_POLY = 0     # p(t) = c0 + c1 t + c2 t**2   (stepper: interpolation between samples)
DRIVE_SINE = 1     # p(t) = c0 sin(c1 t)          (batch: Y sin(Omega tau))

#: Bisection iterations for the crossing time (2**-52 of the step).
CROSSING_ITERATIONS = 52
#: A batch trajectory whose |state| exceeds this is declared divergent (e.g. escape from the
#: Taylor cubic's well) and stopped.
DIVERGENCE_LIMIT = 1e6

STATUS_OK = 0
STATUS_DIVERGED = 1


@numba.njit(cache=True)
def drive_value(t, kind, c0, c1, c2):
    """Drive ``p(t)`` of the given kind (see :data:`DRIVE_POLY`, :data:`DRIVE_SINE`)."""
    if kind == DRIVE_POLY:
        return c0 + t * (c1 + c2 * t)
    return c0 * math.sin(c1 * t)


@numba.njit(cache=True)
def accel(x1, v1, x2, v2, p, u, n, xi1, xi2, r, a2, a3, model, contact):
    """Accelerations of paper Eq. 6 (model 0, mode ``contact``), Eq. 7 (1) or linear (2)."""
    if model == 0:
        if contact:
            b = x2 + 1.0
            if b < 0.0:
                b = 0.0
            h = (b ** n - 1.0) / n
            c2 = xi2
        else:
            h = -1.0 / n
            c2 = 0.0
    elif model == 1:
        h = x2 + a2 * x2 * x2 + a3 * x2 * x2 * x2
        c2 = xi2
    else:
        h = x2
        c2 = xi2
    d = x1 - x2
    acc1 = -2.0 * xi1 * (v1 - v2) - r * d - p / (u * n)
    acc2 = -2.0 * (u * xi1 + c2) * v2 + 2.0 * u * xi1 * v1 - h + u * r * d + p / n
    return acc1, acc2


@numba.njit(cache=True)
def rk4(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3, model, contact):
    """One classical RK4 step of length ``h`` from time ``t0`` in a fixed contact mode."""
    p = drive_value(t0, kind, c0, c1, c2)
    b1, e1 = accel(x1, v1, x2, v2, p, u, n, xi1, xi2, r, a2, a3, model, contact)
    hh = 0.5 * h
    pm = drive_value(t0 + hh, kind, c0, c1, c2)
    y1 = x1 + hh * v1
    w1 = v1 + hh * b1
    y2 = x2 + hh * v2
    w2 = v2 + hh * e1
    b2, e2 = accel(y1, w1, y2, w2, pm, u, n, xi1, xi2, r, a2, a3, model, contact)
    z1 = x1 + hh * w1
    q1 = v1 + hh * b2
    z2 = x2 + hh * w2
    q2 = v2 + hh * e2
    b3, e3 = accel(z1, q1, z2, q2, pm, u, n, xi1, xi2, r, a2, a3, model, contact)
    pe = drive_value(t0 + h, kind, c0, c1, c2)
    s1 = x1 + h * q1
    g1 = v1 + h * b3
    s2 = x2 + h * q2
    g2 = v2 + h * e3
    b4, e4 = accel(s1, g1, s2, g2, pe, u, n, xi1, xi2, r, a2, a3, model, contact)
    h6 = h / 6.0
    return (x1 + h6 * (v1 + 2.0 * w1 + 2.0 * q1 + g1),
            v1 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
            x2 + h6 * (v2 + 2.0 * w2 + 2.0 * q2 + g2),
            v2 + h6 * (e1 + 2.0 * e2 + 2.0 * e3 + e4))


@numba.njit(cache=True)
def hermite(theta, s0, s1, m0, m1):
    """Cubic Hermite interpolant on [0, 1] with values ``s0, s1`` and scaled slopes ``m0, m1``."""
    t2 = theta * theta
    t3 = t2 * theta
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * s0 + (t3 - 2.0 * t2 + theta) * m0
            + (-2.0 * t3 + 3.0 * t2) * s1 + (t3 - t2) * m1)


@numba.njit(cache=True)
def crossing_fraction(s0, s1, m0, m1):
    """Fraction of the step where the Hermite gap interpolant changes sign (bisection)."""
    lo = 0.0
    hi = 1.0
    for _ in range(CROSSING_ITERATIONS):
        mid = 0.5 * (lo + hi)
        if (hermite(mid, s0, s1, m0, m1) > 0.0) == (s0 > 0.0):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def in_contact(x2, v2):
    """Mode at a point: in contact if ``x2 > -1``, or on the surface and moving in."""
    gap = x2 + 1.0
    return gap > 0.0 or (gap == 0.0 and v2 >= 0.0)


@numba.njit(cache=True)
def step(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3, model, locate):
    """One step with the contact kink located (``locate``) or stepped over (``not locate``).

    Returns ``(x1, v1, x2, v2, crossed)`` with ``crossed`` 1 if a surface crossing was located.
    """
    if model != 0:
        y1, w1, y2, w2 = rk4(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3,
                             model, True)
        return y1, w1, y2, w2, 0
    mode0 = in_contact(x2, v2)
    if not locate:
        # Plain RK4 with the mode evaluated at every stage (for measuring the kink error).
        y1, w1, y2, w2 = rk4_stagewise(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r)
        return y1, w1, y2, w2, 0
    y1, w1, y2, w2 = rk4(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3,
                         model, mode0)
    gap1 = y2 + 1.0
    mode1 = gap1 > 0.0 or (gap1 == 0.0 and w2 >= 0.0)
    if mode1 == mode0:
        return y1, w1, y2, w2, 0
    theta = crossing_fraction(x2 + 1.0, gap1, h * v2, h * w2)
    ha = theta * h
    a1_, b1_, a2_, b2_ = rk4(x1, v1, x2, v2, t0, ha, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3,
                             model, mode0)
    y1, w1, y2, w2 = rk4(a1_, b1_, a2_, b2_, t0 + ha, h - ha, kind, c0, c1, c2, u, n, xi1, xi2, r,
                         a2, a3, model, mode1)
    return y1, w1, y2, w2, 1


@numba.njit(cache=True)
def rk4_stagewise(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r):
    """Exact-model RK4 step that decides the mode at each stage (no crossing location)."""
    a2 = 0.0
    a3 = 0.0
    p = drive_value(t0, kind, c0, c1, c2)
    b1, e1 = accel(x1, v1, x2, v2, p, u, n, xi1, xi2, r, a2, a3, 0, x2 > -1.0)
    hh = 0.5 * h
    pm = drive_value(t0 + hh, kind, c0, c1, c2)
    y1 = x1 + hh * v1
    w1 = v1 + hh * b1
    y2 = x2 + hh * v2
    w2 = v2 + hh * e1
    b2, e2 = accel(y1, w1, y2, w2, pm, u, n, xi1, xi2, r, a2, a3, 0, y2 > -1.0)
    z1 = x1 + hh * w1
    q1 = v1 + hh * b2
    z2 = x2 + hh * w2
    q2 = v2 + hh * e2
    b3, e3 = accel(z1, q1, z2, q2, pm, u, n, xi1, xi2, r, a2, a3, 0, z2 > -1.0)
    pe = drive_value(t0 + h, kind, c0, c1, c2)
    s1 = x1 + h * q1
    g1 = v1 + h * b3
    s2 = x2 + h * q2
    g2 = v2 + h * e3
    b4, e4 = accel(s1, g1, s2, g2, pe, u, n, xi1, xi2, r, a2, a3, 0, s2 > -1.0)
    h6 = h / 6.0
    return (x1 + h6 * (v1 + 2.0 * w1 + 2.0 * q1 + g1),
            v1 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
            x2 + h6 * (v2 + 2.0 * w2 + 2.0 * q2 + g2),
            v2 + h6 * (e1 + 2.0 * e2 + 2.0 * e3 + e4))


@numba.njit(cache=True)
def rk_tableau(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3, model,
               contact, A, B, C, K):
    """One step of the explicit Runge-Kutta method ``(A, B, C)`` in a fixed contact mode.

    ``K`` (shape ``(stages, 4)``) is caller-provided stage storage, so nothing is allocated.
    """
    S = B.shape[0]
    for s in range(S):
        y1 = x1
        w1 = v1
        y2 = x2
        w2 = v2
        for j in range(s):
            a = A[s, j] * h
            if a != 0.0:
                y1 += a * K[j, 0]
                w1 += a * K[j, 1]
                y2 += a * K[j, 2]
                w2 += a * K[j, 3]
        p = drive_value(t0 + C[s] * h, kind, c0, c1, c2)
        acc1, acc2 = accel(y1, w1, y2, w2, p, u, n, xi1, xi2, r, a2, a3, model, contact)
        K[s, 0] = w1
        K[s, 1] = acc1
        K[s, 2] = w2
        K[s, 3] = acc2
    y1 = x1
    w1 = v1
    y2 = x2
    w2 = v2
    for s in range(S):
        b = B[s] * h
        y1 += b * K[s, 0]
        w1 += b * K[s, 1]
        y2 += b * K[s, 2]
        w2 += b * K[s, 3]
    return y1, w1, y2, w2


@numba.njit(cache=True)
def step_tableau(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r, a2, a3, model,
                 A, B, C, K):
    """High-order step with the surface crossing located to round-off (regula falsi).

    The Hermite cubic is only O(h**4) accurate, which would cap a high-order method at order 4
    near a crossing; instead the crossing fraction ``theta`` is the root of
    ``g(theta) = x2(after a substep of theta h) + 1``, found by the Illinois variant of regula
    falsi on the bracket [0, 1]. Each evaluation is one substep; crossings are rare.
    """
    if model != 0:
        y1, w1, y2, w2 = rk_tableau(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2,
                                    r, a2, a3, model, True, A, B, C, K)
        return y1, w1, y2, w2, 0
    mode0 = in_contact(x2, v2)
    y1, w1, y2, w2 = rk_tableau(x1, v1, x2, v2, t0, h, kind, c0, c1, c2, u, n, xi1, xi2, r,
                                a2, a3, model, mode0, A, B, C, K)
    gap1 = y2 + 1.0
    mode1 = gap1 > 0.0 or (gap1 == 0.0 and w2 >= 0.0)
    if mode1 == mode0:
        return y1, w1, y2, w2, 0
    lo = 0.0
    glo = x2 + 1.0
    hi = 1.0
    ghi = gap1
    theta = crossing_fraction(glo, ghi, h * v2, h * w2)  # Hermite start
    side = 0
    for _ in range(60):
        g1, g2, g3, g4 = rk_tableau(x1, v1, x2, v2, t0, theta * h, kind, c0, c1, c2, u, n,
                                    xi1, xi2, r, a2, a3, model, mode0, A, B, C, K)
        g = g3 + 1.0
        if g == 0.0 or hi - lo < 1e-15:
            break
        if (g > 0.0) == (glo > 0.0):
            lo = theta
            glo = g
            if side == -1:
                ghi *= 0.5
            side = -1
        else:
            hi = theta
            ghi = g
            if side == 1:
                glo *= 0.5
            side = 1
        theta = (lo * ghi - hi * glo) / (ghi - glo)
        if not (lo < theta < hi):
            theta = 0.5 * (lo + hi)
    ha = theta * h
    a1_, b1_, a2_, b2_ = rk_tableau(x1, v1, x2, v2, t0, ha, kind, c0, c1, c2, u, n, xi1, xi2,
                                    r, a2, a3, model, mode0, A, B, C, K)
    y1, w1, y2, w2 = rk_tableau(a1_, b1_, a2_, b2_, t0 + ha, h - ha, kind, c0, c1, c2, u, n,
                                xi1, xi2, r, a2, a3, model, mode1, A, B, C, K)
    return y1, w1, y2, w2, 1


@numba.njit(cache=True)
def step_min_x2(x2a, v2a, x2b, v2b, h):
    """Minimum of ``x2`` over one step on its cubic Hermite interpolant (O(h**4) accurate)."""
    lo = x2a if x2a < x2b else x2b
    if not (v2a < 0.0 and v2b > 0.0):
        return lo
    # dH/dtheta = A theta**2 + B theta + C for H = hermite(theta, x2a, x2b, h v2a, h v2b)
    m0 = h * v2a
    m1 = h * v2b
    A = 6.0 * x2a + 3.0 * m0 - 6.0 * x2b + 3.0 * m1
    B = -6.0 * x2a - 4.0 * m0 + 6.0 * x2b - 2.0 * m1
    C = m0
    if A == 0.0:
        if B != 0.0:
            th = -C / B
            if 0.0 < th < 1.0:
                val = hermite(th, x2a, x2b, m0, m1)
                if val < lo:
                    lo = val
        return lo
    disc = B * B - 4.0 * A * C
    if disc < 0.0:
        return lo
    sq = math.sqrt(disc)
    for th in ((-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)):
        if 0.0 < th < 1.0:
            val = hermite(th, x2a, x2b, m0, m1)
            if val < lo:
                lo = val
    return lo


@numba.njit(cache=True)
def advance_block(state, drive, prev, H, substeps, u, n, xi1, xi2, r, model, locate, quadratic,
                  zs2, ws, m1, m2, Ft, d2, F_scale, out):
    """Advance the real-time stepper over a block of drive samples (no allocation).

    Parameters
    ----------
    state : ndarray, shape (4,)
        Nondimensional state, updated in place.
    drive : ndarray, shape (N,)
        Drive samples [N]; sample ``i`` is the value at the END of sample ``i``.
    prev : ndarray, shape (2,)
        Nondimensional drive ``F_d/Ft`` at the last two sample instants before the block,
        ``prev[1]`` the latest; updated in place.
    H : float
        Nondimensional sample length ``omega_s / rate_hz``.
    substeps : int
        RK4 steps per sample.
    u, n, xi1, xi2, r : float
    model : int
    locate : bool
    quadratic : bool
        Interpolate the drive inside a sample by the parabola through the last three samples
        (``True``) or by the line through the last two (``False``); neither looks ahead.
    zs2, ws, m1, m2, Ft, d2, F_scale : float
        Dimensional scales; the drive is made nondimensional by ``F_scale = Ft``.
    out : ndarray, shape (N, 11)
        Rows written in the column order of :mod:`vibrator_sim.dynamics.stepper`.

    Returns
    -------
    crossings : int
        Located surface crossings in the block.
    """
    a2 = (n - 1.0) / 2.0
    a3 = (n - 1.0) * (n - 2.0) / 6.0
    x1 = state[0]
    v1 = state[1]
    x2 = state[2]
    v2 = state[3]
    h = H / substeps
    vel = zs2 * ws
    acc = zs2 * ws * ws
    crossings = 0
    d_before = prev[0]
    d_start = prev[1]
    for i in range(drive.shape[0]):
        d_end = drive[i] / F_scale
        if quadratic:
            # Parabola through (-H, d_before), (0, d_start), (H, d_end), on s in [0, H].
            c1 = (d_end - d_before) / (2.0 * H)
            c2 = (d_end - 2.0 * d_start + d_before) / (2.0 * H * H)
        else:
            c1 = (d_end - d_start) / H
            c2 = 0.0
        for j in range(substeps):
            x1, v1, x2, v2, c = step(x1, v1, x2, v2, j * h, h, DRIVE_POLY, d_start, c1, c2,
                                     u, n, xi1, xi2, r, a2, a3, model, locate)
            crossings += c
        on = in_contact(x2, v2) if model == 0 else True
        acc1, acc2 = accel(x1, v1, x2, v2, d_end, u, n, xi1, xi2, r, a2, a3, model, on)
        z2 = x2 * zs2
        z2d = v2 * vel
        z1dd = acc1 * acc
        z2dd = acc2 * acc
        if model == 0:
            b = x2 + 1.0
            if b < 0.0:
                b = 0.0
            f = Ft * b ** n if on else 0.0
            gate = 1.0 if on else 0.0
        elif model == 1:
            f = Ft * (1.0 + n * (x2 + a2 * x2 * x2 + a3 * x2 * x2 * x2))
            gate = 1.0
        else:
            f = Ft * (1.0 + n * x2)
            gate = 1.0
        out[i, 0] = x1 * zs2
        out[i, 1] = v1 * vel
        out[i, 2] = z1dd
        out[i, 3] = z2
        out[i, 4] = z2d
        out[i, 5] = z2dd
        out[i, 6] = f
        out[i, 7] = f + gate * d2 * z2d - Ft
        out[i, 8] = -(m1 * z1dd + m2 * z2dd)
        out[i, 9] = drive[i]
        out[i, 10] = 1.0 if x2 > -1.0 else 0.0
        d_before = d_start
        d_start = d_end
    prev[0] = d_before
    prev[1] = d_start
    state[0] = x1
    state[1] = v1
    state[2] = x2
    state[3] = v2
    return crossings


@numba.njit(cache=True)
def integrate_batch_kernel(pars, x0, periods, spp, model, locate, strobe, full, record_full,
                           min_x2, crossings, status, use_tableau, TA, TB, TC, TK):
    """Fixed-step RK4 over a batch; ``spp`` steps per forcing period ``2 pi / Omega``.

    Parameters
    ----------
    pars : ndarray, shape (B, 7)
        Columns ``Omega, Y, n, xi1, xi2, u, r``.
    x0 : ndarray, shape (B, 4)
    periods, spp : int
    model : int
    locate : bool
    strobe : ndarray, shape (B, periods + 1, 4)
        Written with the state at ``tau = k 2 pi/Omega``.
    full : ndarray, shape (B, periods*spp + 1, 4) or (1, 1, 4)
        Written if ``record_full``.
    record_full : bool
    min_x2 : ndarray, shape (B,)
        Minimum of ``x2`` over the run (Hermite-refined inside steps).
    crossings : ndarray, shape (B,), int64
        Located surface crossings.
    status : ndarray, shape (B,), int64
        :data:`STATUS_OK` or :data:`STATUS_DIVERGED`.
    use_tableau : bool
        Step with the tableau ``(TA, TB, TC)`` (stage storage ``TK``) instead of classical
        RK4.
    """
    B = pars.shape[0]
    for b in range(B):
        Om = pars[b, 0]
        Y = pars[b, 1]
        n = pars[b, 2]
        xi1 = pars[b, 3]
        xi2 = pars[b, 4]
        u = pars[b, 5]
        r = pars[b, 6]
        a2 = (n - 1.0) / 2.0
        a3 = (n - 1.0) * (n - 2.0) / 6.0
        h = 2.0 * math.pi / (Om * spp)
        x1 = x0[b, 0]
        v1 = x0[b, 1]
        x2 = x0[b, 2]
        v2 = x0[b, 3]
        lo = x2
        nc = 0
        st = STATUS_OK
        strobe[b, 0, 0] = x1
        strobe[b, 0, 1] = v1
        strobe[b, 0, 2] = x2
        strobe[b, 0, 3] = v2
        if record_full:
            full[b, 0, 0] = x1
            full[b, 0, 1] = v1
            full[b, 0, 2] = x2
            full[b, 0, 3] = v2
        idx = 0
        for k in range(periods):
            if st != STATUS_OK:
                break
            for j in range(spp):
                # Local time within the period keeps sin(Omega tau) exactly periodic.
                if use_tableau:
                    y1, w1, y2, w2, c = step_tableau(x1, v1, x2, v2, j * h, h, DRIVE_SINE, Y,
                                                     Om, 0.0, u, n, xi1, xi2, r, a2, a3, model,
                                                     TA, TB, TC, TK)
                else:
                    y1, w1, y2, w2, c = step(x1, v1, x2, v2, j * h, h, DRIVE_SINE, Y, Om, 0.0,
                                             u, n, xi1, xi2, r, a2, a3, model, locate)
                m = step_min_x2(x2, v2, y2, w2, h)
                if m < lo:
                    lo = m
                nc += c
                x1 = y1
                v1 = w1
                x2 = y2
                v2 = w2
                idx += 1
                if record_full:
                    full[b, idx, 0] = x1
                    full[b, idx, 1] = v1
                    full[b, idx, 2] = x2
                    full[b, idx, 3] = v2
                if not (abs(x1) < DIVERGENCE_LIMIT and abs(v1) < DIVERGENCE_LIMIT
                        and abs(x2) < DIVERGENCE_LIMIT and abs(v2) < DIVERGENCE_LIMIT):
                    st = STATUS_DIVERGED
                    break
            if st != STATUS_OK:
                break
            strobe[b, k + 1, 0] = x1
            strobe[b, k + 1, 1] = v1
            strobe[b, k + 1, 2] = x2
            strobe[b, k + 1, 3] = v2
        if st != STATUS_OK:
            lo = -np.inf
            for kk in range(k + 1, periods + 1):
                for q in range(4):
                    strobe[b, kk, q] = np.nan
            if record_full:
                for ii in range(idx + 1, full.shape[1]):
                    for q in range(4):
                        full[b, ii, q] = np.nan
                for q in range(4):
                    full[b, idx, q] = np.nan
        min_x2[b] = lo
        crossings[b] = nc
        status[b] = st
