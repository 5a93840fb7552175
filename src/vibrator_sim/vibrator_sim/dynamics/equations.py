"""Right-hand sides, energies and the linear frequency response of the TDOF model (plain numpy).

Two independent writings of the same equations, used by the reference integrator and by the
tests that check the scaling:

* :func:`accel_nondimensional` -- paper Eq. 6 (exact), Eq. 7 (taylor) or its tangent (linear),
  with a general drive ``p(tau) = F_d(t)/Ft`` in place of ``Y sin(Omega tau)``::

      x1'' = -2 xi1 (x1' - x2') - r (x1 - x2) - p/(u n)
      x2'' = -2 (u xi1 + c2) x2' + 2 u xi1 x1' - h(x2) + u r (x1 - x2) + p/n

* :func:`accel_dimensional` -- paper Eq. 1/4 with ``F sin(w t)`` replaced by ``F_d(t)`` [N]::

      m1 z1'' = -d1 (z1' - z2') - k1 (z1 - z2) - F_d
      m2 z2'' = -(d1 + g d2) z2' + d1 z1' - [f(z2 + zs2) - Ft] + k1 (z1 - z2) + F_d

Unilateral ground (model ``'exact'``): out of contact (``x2 < -1``, i.e. ``z2 + zs2 < 0``)
neither the power-law spring nor the ground damper acts: ``f = 0`` and the damper gate
``g = 0`` (``c2 = 0`` in the nondimensional form). This is the one place where the exact model
goes beyond the literal paper Eq. 6, which keeps ``2 xi2 x2'`` everywhere because it never
considers loss of contact; a ground that cannot pull cannot damp a plate in the air either.
The bilateral ``'taylor'`` and ``'linear'`` models keep the damper always, exactly as Eq. 7.

``contact`` arguments select the mode explicitly (``True``: in contact). Integrators hold the
mode fixed inside a step and switch it only at a located crossing, so the vector field is
smooth on every step; the in-contact field is continued past the surface by clipping the
base of the power law at 0.

State vectors are ``x = (x1, x1', x2, x2')`` (nondimensional) and ``z = (z1, z1', z2, z2')``
[m, m/s] about the static equilibrium, positive downward (into the ground).

References
----------
.. [1] The seed paper, Eq. 1, 4, 6, 7; MODEL.md Sec. 1-3.
"""
import numpy as np

from .restoring import check_model, restoring_potential, taylor_coefficients


def accel_nondimensional(x, p, *, u, n, xi1, xi2, r, model='exact', contact=None):
    """Accelerations ``(x1'', x2'')`` of paper Eq. 6/7 with drive ``p = F_d/Ft``.

    Parameters
    ----------
    x : array_like, shape (4, ...)
        ``(x1, x1', x2, x2')`` [-].
    p : float or ndarray
        Drive over static load, ``F_d/Ft`` [-] (``Y sin(Omega tau)`` in the paper).
    u, n, xi1, xi2, r : float
        Nondimensional groups (:class:`~vibrator_sim.dynamics.params.NondimensionalParams`).
    model : {'exact', 'taylor', 'linear'}
    contact : bool or ndarray of bool, optional
        Contact mode for the exact model; default ``x2 > -1``.

    Returns
    -------
    a1, a2 : float or ndarray
        ``x1''`` and ``x2''`` [-].
    """
    code = check_model(model)
    x1, v1, x2, v2 = (np.asarray(c, dtype=float) for c in x)
    if code == 0:
        on = (x2 > -1.0) if contact is None else np.asarray(contact, dtype=bool)
        base = np.maximum(x2 + 1.0, 0.0)
        h = np.where(on, (base ** n - 1.0) / n, -1.0 / n)
        c2 = np.where(on, xi2, 0.0)
    elif code == 1:
        a2c, a3c = taylor_coefficients(n)
        h = x2 + a2c * x2 * x2 + a3c * x2 * x2 * x2
        c2 = xi2
    else:
        h = x2
        c2 = xi2
    d = x1 - x2
    a1 = -2.0 * xi1 * (v1 - v2) - r * d - p / (u * n)
    a2 = -2.0 * (u * xi1 + c2) * v2 + 2.0 * u * xi1 * v1 - h + u * r * d + p / n
    return a1[()], a2[()]


def contact_force_dimensional(z2, params, model='exact', contact=None):
    """Total contact-spring force ``f(z2 + zs2)`` [N] the ground pushes back with (Eq. 3).

    Parameters
    ----------
    z2 : float or ndarray
        Baseplate displacement about static equilibrium [m], positive into the ground.
    params : DimensionalParams
    model : {'exact', 'taylor', 'linear'}
        ``'exact'``: ``k (z2 + zs2)_+**n`` (>= 0). ``'taylor'``: the cubic Taylor polynomial of
        ``k s**n`` about ``s = zs2``. ``'linear'``: its tangent. The last two can go negative.
    contact : bool or ndarray of bool, optional
        Exact model only: mode (default ``z2 + zs2 > 0``).

    Returns
    -------
    f : float or ndarray
        [N]
    """
    code = check_model(model)
    z2 = np.asarray(z2, dtype=float)
    k, n, zs2 = params.k, params.n, params.zs2
    if code == 0:
        on = (z2 + zs2 > 0.0) if contact is None else np.asarray(contact, dtype=bool)
        return np.where(on, k * np.maximum(z2 + zs2, 0.0) ** n, 0.0)[()]
    # Derivatives of k s**n at s = zs2: n k zs2**(n-1), n (n-1) k zs2**(n-2), ...
    f1 = n * k * zs2 ** (n - 1.0)
    if code == 2:
        return (k * zs2 ** n + f1 * z2)[()]
    f2 = n * (n - 1.0) * k * zs2 ** (n - 2.0)
    f3 = n * (n - 1.0) * (n - 2.0) * k * zs2 ** (n - 3.0)
    return (k * zs2 ** n + f1 * z2 + f2 * z2 ** 2 / 2.0 + f3 * z2 ** 3 / 6.0)[()]


def ground_damper_gate(z2, params, model='exact', contact=None):
    """1 where the ground damper ``d2`` acts, 0 where it does not (exact model out of contact)."""
    if check_model(model) != 0:
        return np.ones_like(np.asarray(z2, dtype=float))[()]
    on = (np.asarray(z2) + params.zs2 > 0.0) if contact is None else np.asarray(contact)
    return np.where(on, 1.0, 0.0)[()]


def accel_dimensional(z, F_d, params, *, model='exact', contact=None):
    """Accelerations ``(z1'', z2'')`` [m/s^2] of paper Eq. 1/4 with drive ``F_d`` [N].

    Parameters
    ----------
    z : array_like, shape (4, ...)
        ``(z1, z1', z2, z2')`` [m, m/s].
    F_d : float or ndarray
        Actuator force [N]: ``-F_d`` on the reaction mass, ``+F_d`` on the baseplate.
    params : DimensionalParams
    model : {'exact', 'taylor', 'linear'}
    contact : bool or ndarray of bool, optional
        Exact model only: mode (default ``z2 + zs2 > 0``).

    Returns
    -------
    a1, a2 : float or ndarray
        [m/s^2]
    """
    z1, w1, z2, w2 = (np.asarray(c, dtype=float) for c in z)
    p = params
    f = contact_force_dimensional(z2, p, model, contact)
    g = ground_damper_gate(z2, p, model, contact)
    a1 = (-p.d1 * (w1 - w2) - p.k1 * (z1 - z2) - F_d) / p.m1
    a2 = (-(p.d1 + g * p.d2) * w2 + p.d1 * w1 - (f - p.Ft) + p.k1 * (z1 - z2) + F_d) / p.m2
    return a1[()], a2[()]


def ground_force_true(z2, z2_dot, params, model='exact', contact=None):
    """Dynamic force the baseplate applies to the ground [N], about the static load.

    ``G = f(z2 + zs2) + g d2 z2' - Ft``: the ground's total reaction on the plate (spring plus
    damper) minus the static load ``Ft``; by Newton's third law it is also the force into the
    ground. Summing the two equations of Eq. 1 cancels the actuator and hydraulic forces, so
    ``-(m1 z1'' + m2 z2'') = G`` exactly: the weighted-sum estimate is the true force in this
    rigid two-mass model. Out of contact (exact model) ``G = -Ft``.
    """
    f = contact_force_dimensional(z2, params, model, contact)
    g = ground_damper_gate(z2, params, model, contact)
    return (f + g * params.d2 * np.asarray(z2_dot, dtype=float) - params.Ft)[()]


def energy_nondimensional(x, *, u, n, r, model='exact'):
    """Conserved energy of the undamped, unforced nondimensional system (paper Eq. 8).

    ``E = u x1'**2/2 + x2'**2/2 + u r (x1 - x2)**2/2 + V(x2)`` in units of ``n Ft zs2``
    (multiply paper Eq. 6's first line by ``u x1'`` and the second by ``x2'`` and add).

    Parameters
    ----------
    x : array_like, shape (4, ...)
    u, n, r : float
    model : {'exact', 'taylor', 'linear'}

    Returns
    -------
    E : float or ndarray
    """
    x1, v1, x2, v2 = (np.asarray(c, dtype=float) for c in x)
    return (0.5 * u * v1 ** 2 + 0.5 * v2 ** 2 + 0.5 * u * r * (x1 - x2) ** 2
            + restoring_potential(x2, n, model))[()]


def energy_dimensional(z, params, model='exact'):
    """Kinetic + hydraulic-spring + contact potential energy [J] (undamped, unforced Eq. 1).

    The contact potential is ``U(z2) = integral_0^z2 [f(s + zs2) - Ft] ds``: the ground spring's
    energy plus the work of the static load.
    """
    z1, w1, z2, w2 = (np.asarray(c, dtype=float) for c in z)
    p = params
    if check_model(model) == 0:
        s = np.maximum(z2 + p.zs2, 0.0)
        U = p.k * (s ** (p.n + 1.0) - p.zs2 ** (p.n + 1.0)) / (p.n + 1.0) - p.Ft * z2
    else:
        U = p.n * p.Ft * p.zs2 * restoring_potential(z2 / p.zs2, p.n, model)
    return (0.5 * p.m1 * w1 ** 2 + 0.5 * p.m2 * w2 ** 2 + 0.5 * p.k1 * (z1 - z2) ** 2 + U)[()]


def linear_frequency_response(Omega, *, u, n, xi1, xi2, r, Y):
    """Complex steady-state amplitudes of the linearised Eq. 6 under ``Y sin(Omega tau)``.

    Solves ``(K - Omega**2 I + i Omega C) X = P`` with
    ``K = [[r, -r], [-u r, 1 + u r]]``, ``C = [[2 xi1, -2 xi1], [-2 u xi1, 2 (u xi1 + xi2)]]``
    and ``P = Y (-1/(u n), 1/n)``; the response is ``x = Im(X exp(i Omega tau))``.

    Parameters
    ----------
    Omega : float or ndarray, shape (m,)
        Drive frequency over ``omega_s`` [-].
    u, n, xi1, xi2, r, Y : float

    Returns
    -------
    X : ndarray, shape (m, 2), complex
        Complex amplitudes of ``x1`` and ``x2``; ``abs(X)`` is the amplitude.
    """
    Omega = np.atleast_1d(np.asarray(Omega, dtype=float))
    K = np.array([[r, -r], [-u * r, 1.0 + u * r]])
    C = np.array([[2.0 * xi1, -2.0 * xi1], [-2.0 * u * xi1, 2.0 * (u * xi1 + xi2)]])
    P = Y * np.array([-1.0 / (u * n), 1.0 / n])
    A = K[None] - Omega[:, None, None] ** 2 * np.eye(2)[None] + 1j * Omega[:, None, None] * C
    return np.linalg.solve(A, np.broadcast_to(P, (Omega.size, 2))[..., None])[..., 0]
