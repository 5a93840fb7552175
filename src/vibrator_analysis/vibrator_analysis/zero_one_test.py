"""The Gottwald-Melbourne 0-1 test for chaos (correlation method).

For a scalar observable ``phi_j``, ``j = 1..N`` (for a forced oscillator: one coordinate of the
stroboscopic Poincare points, which avoids oversampling), and a frequency ``c in (0, pi)``::

    p_c(n) = sum_{j<=n} phi_j cos(j c),     q_c(n) = sum_{j<=n} phi_j sin(j c)
    M_c(n) = 1/(N - n) sum_{j=1}^{N-n} [(p_c(j+n) - p_c(j))**2 + (q_c(j+n) - q_c(j))**2]
    D_c(n) = M_c(n) - (E phi)**2 (1 - cos(n c))/(1 - cos c)          (oscillatory term removed)
    K_c    = corr(xi, Delta),  xi = (1, ..., n_cut),  Delta = (D_c(1), ..., D_c(n_cut))

``K = median_c K_c`` over ``n_c`` values of ``c`` drawn uniformly from ``(pi/5, 4 pi/5)``
(avoiding the resonances at 0 and pi); ``n_cut = N/10``. ``K`` is near 1 for chaotic, near 0
for regular (periodic or quasi-periodic) dynamics. The median discards the isolated
resonant ``c`` where a regular orbit gives ``K_c`` near 1.

``M_c(n)`` for all ``n`` at once costs O(N log N) per ``c``: with ``z = p + i q``,
``sum_j |z_{j+n} - z_j|**2 = sum_{j>n} |z_j|**2 + sum_{j<=N-n} |z_j|**2
- 2 Re sum_j z_{j+n} conj(z_j)``, the last term an FFT autocorrelation.

References
----------
.. [1] G. A. Gottwald, I. Melbourne, "On the implementation of the 0-1 test for chaos",
       SIAM J. Appl. Dyn. Syst. 8 (2009) 129-145.
.. [2] G. A. Gottwald, I. Melbourne, "A new test for chaos in deterministic systems",
       Proc. R. Soc. Lond. A 460 (2004) 603-611.
"""
import dataclasses

import numpy as np
import scipy.fft

DEFAULT_NC = 100
DEFAULT_SEED = 20090101
#: Threshold on K used by :func:`is_chaotic` (the test's two limits are 0 and 1).
CHAOS_THRESHOLD = 0.5


@dataclasses.dataclass
class ZeroOneResult:
    """Output of :func:`zero_one_test`.

    Attributes
    ----------
    K : float
        Median of ``K_c`` (near 0 regular, near 1 chaotic).
    Kc : ndarray, shape (n_c,)
        ``K_c`` per frequency.
    c : ndarray, shape (n_c,)
        The frequencies used [rad].
    """

    K: float
    Kc: np.ndarray
    c: np.ndarray


def mean_square_displacement(phi, c, n_cut):
    """``M_c(n)`` for ``n = 1..n_cut`` and every ``c`` (see the module docstring).

    Parameters
    ----------
    phi : ndarray, shape (N,)
    c : ndarray, shape (n_c,)
    n_cut : int
        < N.

    Returns
    -------
    M : ndarray, shape (n_c, n_cut)
    """
    N = phi.size
    j = np.arange(1, N + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * np.outer(c, j)), axis=1)       # (n_c, N)
    a2 = np.abs(z) ** 2
    csum = np.concatenate([np.zeros((c.size, 1)), np.cumsum(a2, axis=1)], axis=1)
    L = scipy.fft.next_fast_len(2 * N)
    Z = scipy.fft.fft(z, L, axis=1)
    # ac[m] = sum_j z_{j+m} conj(z_j)
    ac = scipy.fft.ifft(np.abs(Z) ** 2, axis=1)[:, :N]
    n = np.arange(1, n_cut + 1)
    s_hi = csum[:, N][:, None] - csum[:, n]                 # sum_{j > n} |z_j|^2
    s_lo = csum[:, N - n]                                   # sum_{j <= N - n} |z_j|^2
    total = s_hi + s_lo - 2.0 * ac[:, n].real
    return total / (N - n)[None, :]


def zero_one_test(phi, *, n_c=DEFAULT_NC, seed=DEFAULT_SEED, n_cut=None):
    """Gottwald-Melbourne 0-1 test, correlation method, median over random ``c``.

    Parameters
    ----------
    phi : array_like, shape (N,)
        Observable series, N >= 100, finite. Use a sampling that is not much finer than the
        dynamics' own time scale (Poincare points for flows).
    n_c : int
        Number of random frequencies, >= 1.
    seed : int
        Seed of the generator drawing ``c`` (results are reproducible).
    n_cut : int, optional
        Largest lag ``n``; default ``N // 10``.

    Returns
    -------
    ZeroOneResult
    """
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 1 or phi.size < 100:
        raise ValueError(f'phi has shape {phi.shape}: must be 1-D with N >= 100 samples')
    if not np.all(np.isfinite(phi)):
        raise ValueError('phi contains NaN or inf')
    if not isinstance(n_c, (int, np.integer)) or n_c < 1:
        raise ValueError(f'n_c = {n_c!r} is out of range: must be an integer >= 1')
    N = phi.size
    n_cut = N // 10 if n_cut is None else n_cut
    if not isinstance(n_cut, (int, np.integer)) or not 2 <= n_cut < N:
        raise ValueError(f'n_cut = {n_cut!r} is out of range: must be an integer in [2, {N})')
    if np.ptp(phi) == 0.0:
        # A constant series is a fixed point: regular by definition (the correlation of a
        # pure oscillation with n is undefined).
        return ZeroOneResult(K=0.0, Kc=np.zeros(n_c), c=np.full(n_c, np.nan))
    rng = np.random.default_rng(seed)
    c = rng.uniform(np.pi / 5.0, 4.0 * np.pi / 5.0, n_c)
    M = mean_square_displacement(phi, c, n_cut)
    n = np.arange(1, n_cut + 1)
    Vosc = np.mean(phi) ** 2 * (1.0 - np.cos(np.outer(c, n))) / (1.0 - np.cos(c))[:, None]
    D = M - Vosc
    xi = n - n.mean()
    Dc = D - D.mean(axis=1, keepdims=True)
    denom = np.sqrt(np.sum(xi ** 2) * np.sum(Dc ** 2, axis=1))
    with np.errstate(invalid='ignore', divide='ignore'):
        Kc = np.where(denom > 0.0, Dc @ xi / denom, 0.0)
    return ZeroOneResult(K=float(np.median(Kc)), Kc=Kc, c=c)


def is_chaotic(K, threshold=CHAOS_THRESHOLD):
    """``K > threshold``: the chaos flag published with a Poincare section."""
    return bool(K > threshold)
