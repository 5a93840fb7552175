"""Fit of the contact law f(x) = k x^n (paper Eq. 3) to a force-approach curve.

Two methods, both reported because they weight the data differently:

- ``'linear'``: nonlinear least squares on f itself (scipy ``curve_fit``, trust-region);
  large forces dominate, as in the paper's use of f near the static load.
- ``'loglog'``: ordinary least squares of log f = log k + n log x; every point has the
  same relative weight, so the small-force start of the curve counts as much as the end.

Confidence intervals are the usual asymptotic ones: parameter covariance from the
Jacobian and the residual variance, times the Student-t quantile with N - 2 degrees
of freedom. For ``'loglog'`` the interval of k is exp(CI of log k), not symmetric.

The fit window (``FitWindow``) is given in force, as fractions of the static load Ft:
by default from first contact (f > 0) to 1.2 Ft, i.e. the static load with a 20 % margin,
the range the dynamics visits when the baseplate oscillates about zs2.
"""
from dataclasses import dataclass, field
import math

import numpy as np
from scipy import optimize, stats

#: Fit methods accepted by :func:`fit_power_law`.
FIT_METHODS = ('linear', 'loglog')


@dataclass(frozen=True)
class FitWindow:
    """Force window of the fit, as fractions of the static load Ft.

    Parameters
    ----------
    f_min_frac : float
        Points with f <= f_min_frac * Ft are dropped, >= 0 (0: from first contact).
    f_max_frac : float
        Points with f > f_max_frac * Ft are dropped, > f_min_frac. The curve must reach it
        for the window to be complete; otherwise all points up to the end are used and
        the result says so.
    """

    f_min_frac: float = 0.0
    f_max_frac: float = 1.2

    def __post_init__(self):
        if not (math.isfinite(self.f_min_frac) and self.f_min_frac >= 0):
            raise ValueError(f'f_min_frac = {self.f_min_frac!r} is out of range: must be >= 0')
        if not (math.isfinite(self.f_max_frac) and self.f_max_frac > self.f_min_frac):
            raise ValueError(f'f_max_frac = {self.f_max_frac!r} is out of range: must be > '
                             f'f_min_frac = {self.f_min_frac!r}')


@dataclass(frozen=True)
class PowerLawFit:
    """Result of a power-law fit.

    Attributes
    ----------
    k : float
        Coefficient [N/m^n] (units of f over units of x to the n).
    n : float
        Exponent [-].
    ci_k, ci_n : (float, float)
        Confidence intervals at ``confidence``.
    r_squared : float
        Coefficient of determination of the fitted quantity (f for 'linear', log f for
        'loglog').
    r_squared_linear : float
        R^2 of f itself, comparable between the methods.
    method : str
    confidence : float
    x, f : ndarray, shape (N,)
        The points used [m], [N].
    residuals : ndarray, shape (N,)
        f - k x^n [N] (linear) or log f - log(k x^n) [-] (loglog).
    """

    k: float
    n: float
    ci_k: tuple
    ci_n: tuple
    r_squared: float
    r_squared_linear: float
    method: str
    confidence: float
    x: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    residuals: np.ndarray = field(repr=False)

    def __call__(self, x):
        """Fitted force k x^n [N] at approaches ``x`` [m] (0 for x <= 0)."""
        x = np.asarray(x, dtype=float)
        return self.k * np.where(x > 0, x, 0.0) ** self.n


def select_window(x, f, Ft, window=FitWindow()):
    """Points of the curve inside the fit window.

    Parameters
    ----------
    x, f : array_like, shape (N,)
        Approach [m] and force [N], x increasing.
    Ft : float
        Static load [N] that scales the window, > 0.
    window : FitWindow

    Returns
    -------
    x_sel, f_sel : ndarray
    complete : bool
        True if the curve reaches ``window.f_max_frac * Ft``.
    """
    x, f = _check_xy(x, f)
    if not (math.isfinite(Ft) and Ft > 0):
        raise ValueError(f'Ft = {Ft!r} N is out of range: must be > 0')
    sel = (x > 0) & (f > window.f_min_frac * Ft) & (f <= window.f_max_frac * Ft)
    complete = bool(np.any(f >= window.f_max_frac * Ft))
    return x[sel], f[sel], complete


def _check_xy(x, f):
    x = np.asarray(x, dtype=float)
    f = np.asarray(f, dtype=float)
    if x.ndim != 1 or x.shape != f.shape:
        raise ValueError(f'x and f must be 1-D of equal length, got {x.shape} and {f.shape}')
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(f))):
        raise ValueError('x or f contains NaN or inf: the curve must be finite')
    return x, f


def fit_power_law(x, f, *, method='linear', confidence=0.95):
    """Fit f = k x^n.

    Parameters
    ----------
    x : array_like, shape (N,)
        Approach [m], > 0.
    f : array_like, shape (N,)
        Force [N], > 0.
    method : {'linear', 'loglog'}
    confidence : float
        Level of the confidence intervals, in (0, 1).

    Returns
    -------
    PowerLawFit

    Examples
    --------
    >>> x = np.linspace(1e-3, 5e-3, 10)
    >>> r = fit_power_law(x, 2e9 * x ** 1.5)
    >>> round(r.n, 9), round(r.k / 2e9, 9)
    (1.5, 1.0)
    """
    x, f = _check_xy(x, f)
    if method not in FIT_METHODS:
        raise ValueError(f'method = {method!r} is out of range: must be one of {FIT_METHODS}')
    if not (0 < confidence < 1):
        raise ValueError(f'confidence = {confidence!r} is out of range: must be in (0, 1)')
    if x.size < 3:
        raise ValueError(f'x has {x.size} points: a power-law fit needs >= 3 (widen the '
                         'window or add load steps)')
    if np.any(x <= 0):
        raise ValueError('x must be > 0 inside the fit window')
    pos = f > 0
    if method == 'loglog' and not np.all(pos):
        raise ValueError('f must be > 0 inside the fit window for the loglog method')
    if np.count_nonzero(pos) < 2:
        raise ValueError('f must be > 0 at two points at least for a starting guess')
    dof = x.size - 2
    tq = stats.t.ppf(0.5 + confidence / 2, dof)
    # Log-log least squares: the loglog fit itself, and the linear fit's starting guess
    # (from the positive forces only; noisy data may dip below zero near first contact).
    lx, lf = np.log(x[pos]), np.log(f[pos])
    A = np.column_stack([np.ones_like(lx), lx])
    coef, *_ = np.linalg.lstsq(A, lf, rcond=None)
    if method == 'loglog':
        res = lf - A @ coef
        s2 = float(res @ res) / dof if dof > 0 else 0.0
        cov = s2 * np.linalg.inv(A.T @ A)
        logk, n = coef
        se_logk, se_n = np.sqrt(np.diag(cov))
        k = math.exp(logk)
        ci_k = (math.exp(logk - tq * se_logk), math.exp(logk + tq * se_logk))
        ci_n = (n - tq * se_n, n + tq * se_n)
        r2 = _r2(lf, res)
    else:
        # Fit in scaled variables so that k ~ 1: x / x_ref, f / f_ref.
        x_ref, f_ref = float(x.max()), float(f.max())
        xs, fs = x / x_ref, f / f_ref
        n0 = coef[1]
        k0 = math.exp(coef[0]) * x_ref ** n0 / f_ref

        def model(xv, kk, nn):
            return kk * xv ** nn

        def jac(xv, kk, nn):
            return np.column_stack([xv ** nn, kk * xv ** nn * np.log(xv)])

        popt, pcov = optimize.curve_fit(model, xs, fs, p0=(k0, n0), jac=jac, method='trf',
                                        ftol=1e-15, xtol=1e-15, gtol=1e-15, maxfev=10000)
        ks, n = popt
        if not np.all(np.isfinite(pcov)):
            pcov = np.zeros((2, 2))
        se_ks, se_n = np.sqrt(np.maximum(np.diag(pcov), 0.0))
        # k = ks f_ref / x_ref^n: propagate the covariance of (ks, n) to k (delta method).
        k = ks * f_ref / x_ref ** n
        dk = np.array([f_ref / x_ref ** n, -k * math.log(x_ref)])
        se_k = float(np.sqrt(max(dk @ pcov @ dk, 0.0)))
        ci_k = (k - tq * se_k, k + tq * se_k)
        ci_n = (n - tq * se_n, n + tq * se_n)
        res = f - k * x ** n
        r2 = _r2(f, res)
    r2_lin = _r2(f, f - k * x ** n)
    return PowerLawFit(k=float(k), n=float(n), ci_k=tuple(map(float, ci_k)),
                       ci_n=tuple(map(float, ci_n)), r_squared=float(r2),
                       r_squared_linear=float(r2_lin), method=method, confidence=confidence,
                       x=x, f=f, residuals=res)


def _r2(y, res):
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(res @ res) / ss_tot if ss_tot > 0 else 1.0
