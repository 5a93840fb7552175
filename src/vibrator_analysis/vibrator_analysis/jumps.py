"""Jumps of a steady-state frequency response: location, refinement, hysteresis width, bending.

Definitions (on one measured coordinate of one parameter row of a
:class:`~vibrator_analysis.frequency_response.FrequencyResponse`):

* **Hysteresis region**: the Omega grid points where the up- and down-sweep amplitudes differ
  by more than ``rtol`` times the largest amplitude of the two curves. Two attractors coexist
  there. The grid must put at least one point inside the region to see it.
* **Jumps**: at the high-Omega end of a region the up sweep leaves its branch (between the
  last differing point and the next point); at the low-Omega end the down sweep does.
  A jump is a *jump up* if the amplitude increases across it, a *jump down* otherwise.
* **Refinement**: the bracket (last Omega on the branch, first Omega off it) is shrunk by
  testing ``candidates`` equispaced Omegas inside it, each started from the settled
  branch state at the bracket's branch end and settled with the same transient criterion
  as the sweep. A candidate *stayed* if its amplitude is on the branch side of the midpoint
  between the amplitudes at the two ends of the bracket. The new bracket is the last
  candidate that stayed and the first that left; its branch end carries the settled state of
  that candidate (continuation). This repeats until the bracket is at most ``omega_tol``
  wide; the jump frequency is the bracket's midpoint, accurate to ``omega_tol/2`` (plus the
  delay of the transient criterion near the fold, where the approach slows down: a candidate
  that is beyond the fold by less than the transient can resolve is counted as stayed).
* **Hysteresis width**: up-sweep jump frequency minus down-sweep jump frequency of a region.
* **Bending**: *softening* (curve bends to lower Omega) when the up sweep jumps *up* in
  amplitude; *hardening* when the up sweep jumps *down*.

References
----------
.. [1] A. H. Nayfeh, D. T. Mook, *Nonlinear Oscillations*, Wiley 1979, Sec. 4.1.4
       (the jump phenomenon of the Duffing equation).
.. [2] M. Krack, J. Gross, *Harmonic Balance for Nonlinear Vibration Problems*, Springer 2019
       (turning points of frequency responses; the NLvib tool).
"""
import dataclasses
import logging

import numpy as np

from .frequency_response import steady_state_point, steps_for

logger = logging.getLogger(__name__)

DEFAULT_HYSTERESIS_RTOL = 0.05
DEFAULT_OMEGA_TOL = 1e-4
DEFAULT_CANDIDATES = 8


@dataclasses.dataclass
class Jump:
    """A refined jump of one sweep.

    Attributes
    ----------
    sweep : {'up', 'down'}
        Sweep direction in which it occurs.
    kind : {'jump_up', 'jump_down'}
        Amplitude increases (``jump_up``) or decreases across it.
    omega : float
        Jump frequency: midpoint of ``bracket``.
    bracket : tuple of float
        (last Omega on the branch, first Omega off it), in the sweep's order.
    amplitude_before, amplitude_after : float
        Half peak-to-peak amplitudes at the two ends of the refined bracket.
    row, coord : int
        Parameter row and index into ``FrequencyResponse.coords``.
    """

    sweep: str
    kind: str
    omega: float
    bracket: tuple
    amplitude_before: float
    amplitude_after: float
    row: int
    coord: int


@dataclasses.dataclass
class JumpSummary:
    """All jumps of one row and coordinate, and the numbers of the main hysteresis region.

    Attributes
    ----------
    jumps : list of Jump
    omega_jump_up, omega_jump_down : float
        Frequencies of the upward and downward amplitude jumps of the main region (the one
        with the largest amplitude change); NaN if absent.
    omega_up_sweep, omega_down_sweep : float
        Jump frequencies of the up and the down sweep of the main region.
    hysteresis_width : float
        ``omega_up_sweep - omega_down_sweep`` (NaN unless both are found).
    bending : {'softening', 'hardening', 'none'}
    omega_tol : float
        Bracket width reached.
    regions : list of tuple
        Hysteresis regions as (first, last) Omega grid values.
    """

    jumps: list
    omega_jump_up: float
    omega_jump_down: float
    omega_up_sweep: float
    omega_down_sweep: float
    hysteresis_width: float
    bending: str
    omega_tol: float
    regions: list


def hysteresis_intervals(fr, *, row=0, coord=0, rtol=DEFAULT_HYSTERESIS_RTOL):
    """Index runs ``(i0, i1)`` of the grid where up- and down-sweep amplitudes differ.

    Parameters
    ----------
    fr : FrequencyResponse
    row : int
        Parameter row.
    coord : int
        Index into ``fr.coords``.
    rtol : float
        Relative difference threshold, in (0, 1).

    Returns
    -------
    runs : list of (int, int)
        Inclusive index ranges in increasing Omega.
    """
    if not 0.0 < rtol < 1.0:
        raise ValueError(f'rtol = {rtol!r} is out of range: must be in (0, 1)')
    a = fr.up.half_pp[row, :, coord]
    b = fr.down.half_pp[row, :, coord]
    scale = np.nanmax(np.concatenate([a, b]))
    diff = np.abs(a - b) > rtol * scale
    runs = []
    i = 0
    N = diff.size
    while i < N:
        if diff[i]:
            j = i
            while j + 1 < N and diff[j + 1]:
                j += 1
            runs.append((i, j))
            i = j + 1
        else:
            i += 1
    return runs


def refine_jump(integrate, fr, *, row, coord, sweep, i_from, i_to, omega_tol=DEFAULT_OMEGA_TOL,
                candidates=DEFAULT_CANDIDATES):
    """Shrink the bracket of one jump to ``omega_tol`` (see the module docstring).

    Parameters
    ----------
    integrate : callable
        The periodic integrator used for ``fr``.
    fr : FrequencyResponse
    row, coord : int
    sweep : {'up', 'down'}
    i_from, i_to : int
        Grid indices of the last point on the branch and the first point off it.
    omega_tol : float
        Final bracket width, > 0.
    candidates : int
        Omegas tested per refinement round (one batch), >= 1.

    Returns
    -------
    Jump
    """
    if not (np.isfinite(omega_tol) and omega_tol > 0.0):
        raise ValueError(f'omega_tol = {omega_tol!r} is out of range: must be finite and > 0')
    if not isinstance(candidates, (int, np.integer)) or candidates < 1:
        raise ValueError(f'candidates = {candidates!r} is out of range: must be an integer >= 1')
    br = fr.up if sweep == 'up' else fr.down
    w_from, w_to = float(fr.omega[i_from]), float(fr.omega[i_to])
    state = br.state[row, i_from].copy()
    a_from = float(br.half_pp[row, i_from, coord])
    a_to = float(br.half_pp[row, i_to, coord])
    kw = dict(steps_per_period=fr.steps_per_period, settle_options=fr.settle_options,
              measure_periods=fr.measure_periods, coords=fr.coords, loss_coord=fr.loss_coord,
              loss_level=fr.loss_level)
    rounds = 0
    while abs(w_to - w_from) > omega_tol:
        cand = w_from + (w_to - w_from) * np.arange(1, candidates + 1) / (candidates + 1)
        p = np.repeat(fr.pars[row:row + 1], candidates, axis=0)
        p[:, 0] = cand
        x = np.repeat(state[None], candidates, axis=0)
        spp = steps_for(min(cand), fr.steps_per_period, fr.max_step)
        s, m = steady_state_point(integrate, p, x, **{**kw, 'steps_per_period': spp})
        amp = m.half_pp[:, coord]
        mid = 0.5 * (a_from + a_to)
        stayed = (amp - mid) * (a_from - mid) > 0.0
        left = np.flatnonzero(~stayed)
        if left.size == 0:
            w_from, state, a_from = float(cand[-1]), s.state[-1].copy(), float(amp[-1])
        else:
            j = int(left[0])
            w_to, a_to = float(cand[j]), float(amp[j])
            if j > 0:
                w_from, a_from = float(cand[j - 1]), float(amp[j - 1])
                state = s.state[j - 1].copy()
        rounds += 1
    logger.debug('jump (%s sweep) refined in %d rounds to [%g, %g]', sweep, rounds, w_from, w_to)
    kind = 'jump_up' if a_to > a_from else 'jump_down'
    return Jump(sweep=sweep, kind=kind, omega=0.5 * (w_from + w_to), bracket=(w_from, w_to),
                amplitude_before=a_from, amplitude_after=a_to, row=row, coord=coord)


def find_jumps(integrate, fr, *, row=0, coord=0, rtol=DEFAULT_HYSTERESIS_RTOL,
               omega_tol=DEFAULT_OMEGA_TOL, candidates=DEFAULT_CANDIDATES):
    """Locate and refine every jump of one row and coordinate; summarise the main region.

    Parameters
    ----------
    integrate : callable
        The periodic integrator used for ``fr``.
    fr : FrequencyResponse
    row : int
    coord : int
        Index into ``fr.coords`` (for the TDOF with ``coords=(0, 2)``: 1 is the baseplate).
    rtol, omega_tol, candidates
        See :func:`hysteresis_intervals` and :func:`refine_jump`.

    Returns
    -------
    JumpSummary
    """
    runs = hysteresis_intervals(fr, row=row, coord=coord, rtol=rtol)
    N = fr.omega.size
    jumps = []
    per_region = []
    for i0, i1 in runs:
        up = down = None
        if i1 + 1 < N:
            up = refine_jump(integrate, fr, row=row, coord=coord, sweep='up', i_from=i1,
                             i_to=i1 + 1, omega_tol=omega_tol, candidates=candidates)
            jumps.append(up)
        if i0 - 1 >= 0:
            down = refine_jump(integrate, fr, row=row, coord=coord, sweep='down', i_from=i0,
                               i_to=i0 - 1, omega_tol=omega_tol, candidates=candidates)
            jumps.append(down)
        size = max([abs(j.amplitude_after - j.amplitude_before) for j in (up, down) if j]
                   or [0.0])
        per_region.append((size, up, down))
    nan = float('nan')
    if not per_region:
        return JumpSummary(jumps=[], omega_jump_up=nan, omega_jump_down=nan, omega_up_sweep=nan,
                           omega_down_sweep=nan, hysteresis_width=nan, bending='none',
                           omega_tol=omega_tol, regions=[])
    _, up, down = max(per_region, key=lambda item: item[0])
    main = [j for j in (up, down) if j is not None]
    j_up = [j.omega for j in main if j.kind == 'jump_up']
    j_dn = [j.omega for j in main if j.kind == 'jump_down']
    if up is not None:
        bending = 'softening' if up.kind == 'jump_up' else 'hardening'
    elif down is not None:
        bending = 'softening' if down.kind == 'jump_down' else 'hardening'
    else:
        bending = 'none'
    width = up.omega - down.omega if (up is not None and down is not None) else nan
    return JumpSummary(jumps=jumps, omega_jump_up=j_up[0] if j_up else nan,
                       omega_jump_down=j_dn[0] if j_dn else nan,
                       omega_up_sweep=up.omega if up else nan,
                       omega_down_sweep=down.omega if down else nan, hysteresis_width=width,
                       bending=bending, omega_tol=omega_tol,
                       regions=[(float(fr.omega[a]), float(fr.omega[b])) for a, b in runs])
