"""Surface compliance of an elastic layer bonded to a rigid base (finite-depth ground).

A normal surface traction p(x) = P cos(q x) on a layer of thickness h (bonded to a rigid
base at depth h, frictionless top) deflects the surface by

    w(q) = 2 P / (E' q) * S(q h),        E' = E / (1 - nu^2),

where S -> 1 for q h -> infinity (half-space) and S(x) -> x E' / (2 (lambda + 2 mu)) for
x -> 0 (uniaxial compression of a laterally constrained layer). For a normal load the
displacement field of one Fourier mode is plane strain in the plane of q and z, so S is
computed exactly from the 4 x 4 transfer (state-vector) matrix of that problem:

    y = [U, W, T, S_zz],  u = U sin(qx), w = W cos(qx), s_xz = T sin(qx), s_zz = S_zz cos(qx)
    dy/dz = A y,  A = [[0, q, 1/mu, 0],
                       [-lam q/(lam+2mu), 0, 0, 1/(lam+2mu)],
                       [4 mu (lam+mu) q^2/(lam+2mu), 0, 0, lam q/(lam+2mu)],
                       [0, 0, -q, 0]]

with U = W = 0 at z = -h and T = 0, S_zz = -P at z = 0. The real-space point compliance
(Green's function) follows from the Hankel transform

    g(r) = 1/(pi E') * [1/r - c(r/h)/h],   c(rho) = int_0^inf (1 - S(x)) J0(x rho) dx,

and decays exponentially for r >> h, so a zero-padded (non-periodic) BEM can use it.

References
----------
K. L. Johnson, *Contact Mechanics*, 1985, Sec. 3.2 (Boussinesq point load).
The state-vector method: e.g. W. T. Chen and P. A. Engel, "Impact and contact stress
analysis in multilayer media", Int. J. Solids Struct. 8, 1257-1281 (1972).
"""
from functools import lru_cache

import numpy as np
from scipy.linalg import expm
from scipy.special import j0

from .materials import lame

#: Above this q h the layer is a half-space to double precision (1 - S ~ e^(-2 qh) poly(qh)).
QH_HALF_SPACE = 18.0


def _s_single(x, nu):
    lam, mu = lame(1.0, nu)
    m = lam + 2.0 * mu
    q = 1.0
    A = np.array([[0.0, q, 1.0 / mu, 0.0],
                  [-lam * q / m, 0.0, 0.0, 1.0 / m],
                  [4.0 * mu * (lam + mu) * q * q / m, 0.0, 0.0, lam * q / m],
                  [0.0, 0.0, -q, 0.0]])
    phi = expm(A * x)  # y(0) = phi @ y(-h), with q = 1 and depth x = q h
    sub = phi[2:4, 2:4]
    tb = np.linalg.solve(sub, np.array([0.0, -1.0]))  # T(0) = 0, S_zz(0) = -1
    w0 = phi[1, 2:4] @ tb
    e_star = 1.0 / (1.0 - nu * nu)
    return -w0 * e_star * q / 2.0


def layer_factor(qh, nu):
    """Layer-to-half-space compliance ratio S(q h) [-] for a bonded layer.

    Parameters
    ----------
    qh : array_like
        Wavenumber times layer thickness [-], >= 0.
    nu : float
        Poisson ratio of the layer, in [0, 0.5).

    Returns
    -------
    S : ndarray, shape of ``qh``
    """
    qh = np.asarray(qh, dtype=float)
    table_x, table_s = _layer_table(float(nu))
    out = np.interp(qh, table_x, table_s, right=1.0)
    return out


@lru_cache(maxsize=8)
def _layer_table(nu):
    # S(x)/x is smooth and even in x near 0; tabulate S densely, interpolate linearly.
    x = np.concatenate([np.linspace(0.0, 2.0, 801)[1:], np.linspace(2.0, QH_HALF_SPACE, 1601)[1:]])
    s = np.array([_s_single(xi, nu) for xi in x])
    return np.concatenate([[0.0], x]), np.concatenate([[0.0], s])


def layer_factor_small_qh_slope(nu):
    """dS/d(qh) at qh = 0: E' / (2 (lambda + 2 mu)) with E = 1 (constrained compression)."""
    lam, mu = lame(1.0, nu)
    return (1.0 / (1.0 - nu * nu)) / (2.0 * (lam + 2.0 * mu))


@lru_cache(maxsize=8)
def _hankel_table(nu, rho_max):
    # c(rho) = int_0^inf (1 - S(x)) J0(x rho) dx; 1 - S decays like exp(-2x), so X = QH_HALF_SPACE.
    n_x = int(max(4000, 40 * rho_max * QH_HALF_SPACE / np.pi))
    x = np.linspace(0.0, QH_HALF_SPACE, n_x + 1)
    f = 1.0 - layer_factor(x, nu)
    w = np.full(x.size, x[1] - x[0])
    w[0] = w[-1] = 0.5 * (x[1] - x[0])
    rho = np.linspace(0.0, rho_max, int(rho_max / 0.01) + 2)
    c = np.empty(rho.size)
    for s in range(0, rho.size, 256):
        c[s:s + 256] = j0(np.outer(rho[s:s + 256], x)) @ (w * f)
    return rho, c


def layer_correction(r, h, nu, e_star):
    """Smooth correction Delta(r) [m/N] with g_layer(r) = 1/(pi E' r) + Delta(r).

    Parameters
    ----------
    r : ndarray
        Distances [m], >= 0.
    h : float
        Layer thickness [m], > 0.
    nu : float
        Poisson ratio of the layer.
    e_star : float
        E' = E/(1-nu^2) of the layer [Pa].

    Returns
    -------
    delta : ndarray, shape of ``r``
        For r >> h it tends to -1/(pi E' r), cancelling the half-space tail.
    """
    r = np.asarray(r, dtype=float)
    rho_max = min(float(r.max()) / h, 60.0) + 0.02
    rho_tab, c_tab = _hankel_table(float(nu), round(rho_max, 2))
    rho = r / h
    far = rho > rho_tab[-1] - 0.01
    c = np.interp(np.minimum(rho, rho_tab[-1]), rho_tab, c_tab)
    # Beyond rho ~ 60 the layer's Green's function is below 1e-20 of its near field.
    c = np.where(far, 1.0 / np.maximum(rho, 1e-300), c)
    return -c / (np.pi * e_star * h)
