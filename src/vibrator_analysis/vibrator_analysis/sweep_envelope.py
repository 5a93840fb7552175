"""Amplitude envelope against instantaneous frequency of a sweep record, and its jumps.

This is what a vibrator controller sees: no steady state, only a record swept in frequency.
:class:`SweepEnvelope` takes the record in blocks of samples ``(t, f, z1, z2)`` (as the live
analysis node receives them), keeps only the incomplete cycle between calls, and emits:

* **Envelope points**, one per ``cycles_per_point`` drive cycles. The drive phase is
  ``theta(t) = 2 pi integral f dt`` (trapezoidal rule on the samples; ``f`` in cycles per time
  unit). A point closes each time ``theta/(2 pi)`` passes a multiple of ``cycles_per_point``;
  it carries the mean instantaneous frequency of its samples, the half peak-to-peak of each
  channel over them, and the fraction of samples out of contact if ``in_contact`` is given.
* **Jump events**, on each displacement channel. Over the last ``window_points`` points the
  amplitude factor ``A_i/A_{i-w}`` and the logarithmic slope ``|d ln A/d ln f|`` are
  measured. A *run* starts (and continues) while the slope is at least ``min_log_slope`` and
  the factor is at least ``sqrt(jump_ratio)`` (or at most its inverse) with the same sign
  as the run's. When the run ends, it is a jump if the amplitude changed across it (from
  the window start before the run to its last point) by at least ``jump_ratio``. The slope
  condition separates a jump (a change of attractor, nearly vertical in the ``(f, A)``
  plane) from the flank of a lightly damped linear resonance, whose log slope is at most
  about ``1/(2 zeta)``: choose ``min_log_slope`` above that for the lightest damping
  studied. No run starts during the first ``holdoff_points`` points of a record (the
  start-up transient) nor during ``holdoff_points`` points after a jump (the beating of the
  decaying free oscillation against the new forced one). The event's frequency is that of
  the point with the steepest single-point change inside the run; its amplitude *before* is
  taken where the steep part begins: from the window start, back while each single-point
  change keeps the run's sign and exceeds ``ln(jump_ratio)/(4 window_points)``.

Dependence on the sweep rate: the amplitude lags the fold by the time the state needs to
leave the branch's ghost and reach the other attractor, so an up-sweep jump is seen *above*
the steady-state fold and a down-sweep jump *below* it; the lag shrinks as the sweep slows
and the jumps tend to the steady-state folds of :mod:`vibrator_analysis.jumps` (for a
saddle-node passage the delay in time scales like ``rate**(-1/3)``, hence in frequency
like ``rate**(2/3)``, Haberman 1979; the rise time to the new attractor adds a lag
proportional to the rate).

References
----------
.. [1] R. Haberman, "Slowly varying jump and transition phenomena associated with algebraic
       bifurcation problems", SIAM J. Appl. Math. 37 (1979) 69-106.
.. [2] A. H. Nayfeh, D. T. Mook, *Nonlinear Oscillations*, Wiley 1979, Sec. 4.1.6
       (nonstationary excitation).
"""
import collections
import dataclasses
import math

import numpy as np

DEFAULT_JUMP_RATIO = 1.3
DEFAULT_WINDOW_POINTS = 20
DEFAULT_MIN_LOG_SLOPE = 50.0
DEFAULT_HOLDOFF_POINTS = 60
#: Samples kept for an unfinished cycle before it is dropped (zero drive frequency).
MAX_PENDING_SAMPLES = 1_000_000
CHANNELS = ('z1', 'z2')
MASS_NAMES = {'z1': 'reaction_mass', 'z2': 'baseplate'}


@dataclasses.dataclass
class EnvelopePoint:
    """One envelope point.

    Attributes
    ----------
    t : float
        Time of the point's last sample.
    frequency : float
        Mean instantaneous frequency over the point's samples.
    amplitude : dict
        Half peak-to-peak per channel (``'z1'``, ``'z2'`` and any extra channels).
    loss_fraction : float
        Fraction of samples out of contact (NaN if ``in_contact`` was not given).
    """

    t: float
    frequency: float
    amplitude: dict
    loss_fraction: float


@dataclasses.dataclass
class SweepJump:
    """A jump seen on a sweep record.

    Attributes
    ----------
    t : float
        Time of the steepest point.
    frequency : float
        Instantaneous frequency there.
    channel : str
        ``'z1'`` or ``'z2'``.
    mass : str
        ``'reaction_mass'`` or ``'baseplate'``.
    sweep_direction : {'up', 'down'}
        From the sign of the frequency change across the jump.
    jump_direction : {'up', 'down'}
        Amplitude increases (``'up'``) or decreases.
    amplitude_before, amplitude_after : float
    """

    t: float
    frequency: float
    channel: str
    mass: str
    sweep_direction: str
    jump_direction: str
    amplitude_before: float
    amplitude_after: float


class SweepEnvelope:
    """Incremental amplitude envelope and jump detector for a swept record.

    Parameters
    ----------
    cycles_per_point : float
        Drive cycles per envelope point, > 0.
    jump_ratio : float
        Smallest amplitude factor of a jump, > 1.
    window_points : int
        Points over which the factor and the log slope are measured, >= 1.
    min_log_slope : float
        Smallest ``|d ln A/d ln f|`` of a jump, > 0.
    holdoff_points : int
        Points after the start and after each jump in which no jump may start, >= 0.
    extra_channels : sequence of str
        Further channels (e.g. accelerations ``'a1'``, ``'a2'``) whose half peak-to-peak
        is reported; jumps are detected on ``'z1'`` and ``'z2'`` only.

    Examples
    --------
    >>> env = SweepEnvelope()
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> pts, jumps = env.update(t, np.ones_like(t), np.sin(2 * np.pi * t),
    ...                         2 * np.sin(2 * np.pi * t))
    >>> len(pts), round(pts[3].amplitude['z2'], 3), jumps
    (9, 2.0, [])
    """

    def __init__(self, *, cycles_per_point=1.0, jump_ratio=DEFAULT_JUMP_RATIO,
                 window_points=DEFAULT_WINDOW_POINTS, min_log_slope=DEFAULT_MIN_LOG_SLOPE,
                 holdoff_points=DEFAULT_HOLDOFF_POINTS, extra_channels=()):
        if not (math.isfinite(cycles_per_point) and cycles_per_point > 0.0):
            raise ValueError(f'cycles_per_point = {cycles_per_point!r} is out of range: must '
                             'be finite and > 0')
        if not (math.isfinite(jump_ratio) and jump_ratio > 1.0):
            raise ValueError(f'jump_ratio = {jump_ratio!r} is out of range: must be > 1')
        if not isinstance(window_points, (int, np.integer)) or window_points < 1:
            raise ValueError(f'window_points = {window_points!r} is out of range: must be an '
                             'integer >= 1')
        if not (math.isfinite(min_log_slope) and min_log_slope > 0.0):
            raise ValueError(f'min_log_slope = {min_log_slope!r} is out of range: must be > 0')
        if not isinstance(holdoff_points, (int, np.integer)) or holdoff_points < 0:
            raise ValueError(f'holdoff_points = {holdoff_points!r} is out of range: must be an '
                             'integer >= 0')
        self.holdoff_points = int(holdoff_points)
        self.cycles_per_point = float(cycles_per_point)
        self.jump_ratio = float(jump_ratio)
        self.window_points = int(window_points)
        self.min_log_slope = float(min_log_slope)
        self.channels = CHANNELS + tuple(extra_channels)
        self.points = []
        self.jumps = []
        self.reset()

    def reset(self):
        """Forget the record (start of a new sweep); emitted points and jumps are cleared."""
        self._pending = None           # dict of arrays of the unfinished point
        self._cycles = 0.0             # cycles accumulated at the last pending sample
        self._next_edge = self.cycles_per_point
        self._last_tf = None           # (t, f) of the last sample seen, for the trapezoid
        self._history = collections.deque(maxlen=3 * self.window_points + 1)
        self._runs = {c: None for c in CHANNELS}
        self._quiet_until = {c: self.holdoff_points for c in CHANNELS}
        self.points = []
        self.jumps = []

    # -- input ---------------------------------------------------------------------------------

    def update(self, t, frequency, z1, z2, *, in_contact=None, **extra):
        """Add a block of samples; return the new envelope points and jump events.

        Parameters
        ----------
        t : array_like, shape (N,)
            Sample times, increasing, continuing the previous block.
        frequency : array_like, shape (N,)
            Instantaneous drive frequency [cycles per time unit], >= 0.
        z1, z2 : array_like, shape (N,)
            Displacements of the reaction mass and the baseplate.
        in_contact : array_like of bool, shape (N,), optional
        **extra : array_like, shape (N,)
            Values of the ``extra_channels``.

        Returns
        -------
        points : list of EnvelopePoint
        jumps : list of SweepJump
            Jumps whose run ended inside this block.
        """
        t = np.asarray(t, dtype=float)
        f = np.asarray(frequency, dtype=float)
        block = {'t': t, 'f': f, 'z1': np.asarray(z1, float), 'z2': np.asarray(z2, float)}
        unknown = set(extra) - set(self.channels)
        if unknown:
            raise ValueError(f'channels {sorted(unknown)} are not valid: declare them in '
                             f'extra_channels (now {self.channels[len(CHANNELS):]})')
        for name in self.channels[len(CHANNELS):]:
            if name not in extra:
                raise ValueError(f'channel {name!r} missing from update()')
            block[name] = np.asarray(extra[name], dtype=float)
        block['c'] = (np.ones_like(t) * np.nan if in_contact is None
                      else np.asarray(in_contact, dtype=float))
        for key, arr in block.items():
            if arr.shape != t.shape or arr.ndim != 1:
                raise ValueError(f'{key} has shape {arr.shape}: must match t {t.shape}')
            if key != 'c' and not np.all(np.isfinite(arr)):
                raise ValueError(f'{key} contains NaN or inf')
        if t.size == 0:
            return [], []
        if np.any(np.diff(t) <= 0.0) or (self._last_tf is not None and t[0] <= self._last_tf[0]):
            raise ValueError('t must be strictly increasing across blocks')
        if np.any(f < 0.0):
            raise ValueError('frequency must be >= 0')
        # Cycles at every new sample (trapezoid from the previous sample).
        tp = np.concatenate([[self._last_tf[0]], t]) if self._last_tf else t
        fp = np.concatenate([[self._last_tf[1]], f]) if self._last_tf else f
        inc = 0.5 * (fp[1:] + fp[:-1]) * np.diff(tp)
        if self._last_tf is None:
            inc = np.concatenate([[0.0], inc])
        cyc = self._cycles + np.cumsum(inc)
        self._cycles = float(cyc[-1])
        self._last_tf = (float(t[-1]), float(f[-1]))
        block['cyc'] = cyc
        if self._pending is not None:
            block = {k: np.concatenate([self._pending[k], v]) for k, v in block.items()}
        new_points = []
        start = 0
        cyc = block['cyc']
        while True:
            # First sample at or beyond the next cycle edge closes the point.
            rel = np.searchsorted(cyc[start:], self._next_edge, side='left')
            end = start + rel
            if end >= cyc.size:
                break
            new_points.append(self._close({k: v[start:end + 1] for k, v in block.items()}))
            start = end + 1
            self._next_edge += self.cycles_per_point
            # A long jump in phase (a gap) must not emit empty points.
            while self._next_edge <= cyc[min(start, cyc.size - 1)] and start < cyc.size:
                self._next_edge += self.cycles_per_point
        self._pending = {k: v[start:] for k, v in block.items()}
        if self._pending['t'].size > MAX_PENDING_SAMPLES:
            self._pending = {k: v[-1:] for k, v in self._pending.items()}
        new_jumps = []
        for p in new_points:
            self.points.append(p)
            new_jumps.extend(self._detect(p))
        self.jumps.extend(new_jumps)
        return new_points, new_jumps

    def finish(self):
        """End of the sweep: close the jump runs still open; return their events."""
        out = []
        for ch in CHANNELS:
            if self._runs[ch] is not None:
                event = self._emit(ch)
                if event is not None:
                    out.append(event)
        self.jumps.extend(out)
        return out

    # -- internals -----------------------------------------------------------------------------

    def _close(self, seg):
        amp = {ch: 0.5 * float(seg[ch].max() - seg[ch].min()) for ch in self.channels}
        c = seg['c']
        loss = float(1.0 - np.mean(c)) if np.all(np.isfinite(c)) else float('nan')
        return EnvelopePoint(t=float(seg['t'][-1]), frequency=float(seg['f'].mean()),
                             amplitude=amp, loss_fraction=loss)

    def _detect(self, point):
        self._history.append(point)
        count = len(self.points)          # points so far, this one included
        out = []
        if len(self._history) < 2:
            return out
        hist = self._history
        first = hist[max(0, len(hist) - 1 - self.window_points)]
        prev = hist[-2]
        half = 0.5 * math.log(self.jump_ratio)
        for ch in CHANNELS:
            a0, a1 = first.amplitude[ch], point.amplitude[ch]
            f0, f1 = first.frequency, point.frequency
            sign = 0
            if a0 > 0.0 and a1 > 0.0 and f0 > 0.0 and f1 > 0.0:
                dlnA = math.log(a1 / a0)
                dlnf = abs(math.log(f1 / f0))
                slope = math.inf if dlnf == 0.0 else abs(dlnA) / dlnf
                if abs(dlnA) >= half and slope >= self.min_log_slope:
                    sign = 1 if dlnA > 0.0 else -1
            run = self._runs[ch]
            step = (abs(math.log(point.amplitude[ch] / prev.amplitude[ch]))
                    if point.amplitude[ch] > 0.0 and prev.amplitude[ch] > 0.0 else 0.0)
            if run is not None and sign == run['sign']:
                run['last'] = point
                if step > run['best_step']:
                    run['best'], run['best_step'] = point, step
                continue
            if run is not None:
                event = self._emit(ch)
                if event is not None:
                    out.append(event)
                    self._quiet_until[ch] = count + self.holdoff_points
                    continue
            if sign != 0 and count > self._quiet_until[ch]:
                self._runs[ch] = {'sign': sign, 'before': self._onset(ch, sign), 'best': point,
                                  'best_step': step, 'last': point}
        return out

    def _onset(self, ch, sign):
        """The history point where the steep part of a run of ``sign`` begins."""
        hist = list(self._history)
        j = max(0, len(hist) - 1 - self.window_points)
        small = math.log(self.jump_ratio) / (4.0 * self.window_points)
        while j > 0:
            a0, a1 = hist[j - 1].amplitude[ch], hist[j].amplitude[ch]
            if not (a0 > 0.0 and a1 > 0.0):
                break
            d = math.log(a1 / a0)
            if d * sign <= 0.0 or abs(d) < small:
                break
            j -= 1
        return hist[j]

    def _emit(self, ch):
        """Close the run of ``ch``; a SweepJump if its total change reaches ``jump_ratio``."""
        run = self._runs[ch]
        self._runs[ch] = None
        before, after, best = run['before'], run['last'], run['best']
        a0, a1 = before.amplitude[ch], after.amplitude[ch]
        if not (a0 > 0.0 and a1 > 0.0 and abs(math.log(a1 / a0)) >= math.log(self.jump_ratio)):
            return None
        return SweepJump(t=best.t, frequency=best.frequency, channel=ch, mass=MASS_NAMES[ch],
                         sweep_direction='up' if after.frequency >= before.frequency else 'down',
                         jump_direction='up' if a1 > a0 else 'down',
                         amplitude_before=a0, amplitude_after=a1)


def sweep_envelope(t, frequency, z1, z2, *, in_contact=None, **options):
    """Offline envelope and jumps of a whole sweep record (one :class:`SweepEnvelope` block).

    Parameters
    ----------
    t, frequency, z1, z2, in_contact
        As :meth:`SweepEnvelope.update`.
    **options
        Constructor options of :class:`SweepEnvelope`.

    Returns
    -------
    frequency : ndarray, shape (P,)
    amplitude : dict of ndarray, shape (P,)
        Per channel.
    jumps : list of SweepJump
    """
    env = SweepEnvelope(**options)
    env.update(t, frequency, z1, z2, in_contact=in_contact)
    env.finish()
    freq = np.array([p.frequency for p in env.points])
    amp = {ch: np.array([p.amplitude[ch] for p in env.points]) for ch in env.channels}
    return freq, amp, list(env.jumps)
