"""The live analysis of a running sweep, free of ROS: what the analysis node computes.

:class:`LiveAnalysis` is fed the simulator's state blocks and the drive blocks as they arrive
and returns what the node publishes:

* the frequency response of the current sweep, amplitude against instantaneous drive
  frequency (:class:`~vibrator_analysis.sweep_envelope.SweepEnvelope`, one point per
  ``cycles_per_point`` drive cycles), with contact-loss fraction;
* jump events on either mass, as the envelope detects them. The detector's window and
  hold-off are fixed in drive cycles (:data:`JUMP_WINDOW_CYCLES`, :data:`JUMP_HOLDOFF_CYCLES`),
  not in response points, so ``cycles_per_point`` sets only the resolution of the published
  response;
* for stepped-sine dwells (drive frequency constant over a state block), the stroboscopic
  Poincare section of the baseplate at drive phase 0 in nondimensional ``(x2, x2')``, with the
  detected period and the 0-1 test; the first :data:`DWELL_TRANSIENT` of each dwell's points
  are discarded as transient;
* at the end of each sweep, the QC summary (fundamental ground force, phase error against the
  pilot, THD; :func:`vibrator_analysis.qc.sweep_qc`) of the weighted-sum ground force.

Times are in seconds on the graph's clock, frequencies in Hz. The drive is looked up at the
state samples' times by linear interpolation of the received drive samples.
"""
import collections
from dataclasses import dataclass, field
import math

import numpy as np

from vibrator_analysis import qc
from vibrator_analysis.periodicity import detect_period
from vibrator_analysis.poincare import PhaseSectionStream
from vibrator_analysis.sweep_envelope import (DEFAULT_HOLDOFF_POINTS, DEFAULT_WINDOW_POINTS,
                                              SweepEnvelope)
from vibrator_analysis.zero_one_test import is_chaotic, zero_one_test

DWELL_TRANSIENT = 0.5          # fraction of a dwell's section points dropped as transient
DWELL_FREQ_RTOL = 1e-9         # relative spread of the drive frequency over a dwell block
MIN_01_POINTS = 100            # the 0-1 test needs this many section points
QC_WINDOW = 0.5                # s
DRIVE_HISTORY = 5.0            # s of drive blocks kept for the lookup
# State blocks wait for their drive up to this span of state [s]. Drive blocks come 2.5 times
# as often as state blocks and an executor takes one message per topic per turn, so after the
# node has been held up (a busy machine; sim-time runs go at several times real time) the drive
# backlog drains behind the state backlog. A block analysed without its drive is left out of
# the envelope, whose next point then bridges the hole with a few samples of small amplitude:
# a false jump, a missed one, or a sweep end never seen. The former limit of 40 blocks (2 s)
# was passed after a 1 s stall of the node at 7 times real time.
MAX_PENDING_SPAN = 30.0        # s
TAPER_LEVEL = 0.98             # drive peaks below this fraction of the sweep's are tapers
# The jump criterion (factor and log slope over a window, hold-off after the start and after
# a jump) is the envelope's default at one drive cycle per point, the setting validated on the
# Duffing oscillator and the TDOF study case (tests/analysis/test_sweep_envelope.py,
# test_tdof_methods.py). Counted in points it would widen with cycles_per_point: at 4 cycles
# per point an 80-cycle window spans so much frequency that the log slope of a real jump falls
# below the threshold (no jump of the study case was seen at any practical sweep rate).
JUMP_WINDOW_CYCLES = float(DEFAULT_WINDOW_POINTS)     # drive cycles
JUMP_HOLDOFF_CYCLES = float(DEFAULT_HOLDOFF_POINTS)   # drive cycles


@dataclass
class SweepRecord:
    sweep_id: int
    t: list = field(default_factory=list)
    weighted_sum: list = field(default_factory=list)
    f: list = field(default_factory=list)
    phase: list = field(default_factory=list)
    peak: float = 0.0
    last_amplitude: float = 0.0
    end_time: float = math.inf


def _amplitude(force, phase):
    """Drive amplitude [N] of a block of ``F sin(phase)`` samples; NaN if unknown.

    ``|force / sin(phase)|`` where ``|sin(phase)| > 0.5`` (away from the zeros), largest over
    the block. A source that sends no phase (zeros) gives NaN.
    """
    if force is None or len(force) == 0:
        return math.nan
    s = np.sin(np.asarray(phase, float))
    ok = np.abs(s) > 0.5
    if not ok.any():
        return math.nan
    return float(np.max(np.abs(np.asarray(force, float)[ok] / s[ok])))


class LiveAnalysis:
    """Incremental analysis of the graph's sweeps.

    Parameters
    ----------
    omega_s : float
        Linearised natural frequency [rad/s], for the nondimensional Omega.
    zs2 : float
        Static settlement [m], for the nondimensional section coordinates.
    cycles_per_point : float
        Drive cycles per frequency-response point (the jump window stays
        :data:`JUMP_WINDOW_CYCLES` drive cycles long).
    jump_ratio : float
        Smallest amplitude factor counted as a jump.
    min_points : int
        Section points (after the transient) needed to detect a period.
    tolerance : float
        Relative tolerance of "the same section point".
    """

    def __init__(self, *, omega_s, zs2, cycles_per_point=4.0, jump_ratio=1.5, min_points=32,
                 tolerance=1e-3):
        self.omega_s, self.zs2 = float(omega_s), float(zs2)
        self.cycles_per_point = cycles_per_point
        self.jump_ratio = jump_ratio
        self.min_points, self.tolerance = int(min_points), float(tolerance)
        # Drive blocks as received, (t0, fs, frequency, phase); looked up per state block
        # without concatenating the whole history (which would cost O(n) per block).
        self._drive = collections.deque()
        self.sweep = None
        self.envelope = None
        self.dwell_freq = None
        self.section = PhaseSectionStream(0.0)
        self._done = set()
        self._pending_end = None
        self._drive_end = -math.inf
        self._ended_at = -math.inf     # last sample of the latest sweep end received
        self._pending_states = collections.deque()

    # --- inputs -----------------------------------------------------------------------------

    def set_scales(self, omega_s, zs2):
        self.omega_s, self.zs2 = float(omega_s), float(zs2)

    def add_drive(self, t0, fs, frequency, phase, sweep_id, ended, force=None):
        """Record a drive block (``ended``: the block holds the sweep's last sample).

        Returns the outputs of the waiting state blocks this drive completes, as
        :meth:`add_state` (the drive may arrive after the last state block of a run).
        """
        n = len(frequency)
        if n == 0:
            return []
        t_end = t0 + (n - 1) / fs
        peak = _amplitude(force, phase)
        self._drive.append((t0, fs, t_end, np.asarray(frequency, float),
                            np.asarray(phase, float), peak))
        self._drive_end = max(self._drive_end, t_end)
        # Keep what the waiting state blocks still need (the drive may catch up with a backlog
        # of them all at once), else the last DRIVE_HISTORY.
        keep_from = t_end - DRIVE_HISTORY
        if self._pending_states:
            keep_from = min(keep_from, self._pending_states[0][0] - 1.0 / fs)
        while self._drive and self._drive[0][2] < keep_from:
            self._drive.popleft()
        t = np.array([t0, t_end])
        if ended:
            self._ended_at = max(self._ended_at, t_end)
        if ended and self.sweep is not None and self.sweep.sweep_id == sweep_id:
            self.sweep.end_time = t[-1]
        elif ended:
            self._pending_end = (sweep_id, t[-1])
        return self._analyse_ready()

    def add_state(self, t0, fs, sweep_id, z1, z2, z2_dot, in_contact, weighted_sum):
        """Add a state block; return a list of ``(kind, payload)`` outputs.

        A block is analysed once the drive covering it has arrived (drive and state come on
        different topics, in no guaranteed order) or the drive received ends with a sweep's
        last sample (no listen time: nothing more is coming), or when the waiting blocks span
        more than :data:`MAX_PENDING_SPAN`, whichever is first.
        """
        self._pending_states.append((t0, fs, sweep_id, z1, z2, z2_dot, in_contact,
                                     weighted_sum))
        return self._analyse_ready()

    def _analyse_ready(self):
        out = []
        while self._pending_states:
            head = self._pending_states[0]
            t_end = head[0] + (len(head[3]) - 1) / head[1]
            waiting = self._pending_states[-1][0] - head[0]
            covered = t_end <= self._drive_end or -math.inf < self._drive_end <= self._ended_at
            if not covered and waiting <= MAX_PENDING_SPAN:
                break
            out += self._analyse(*self._pending_states.popleft())
        return out

    def _analyse(self, t0, fs, sweep_id, z1, z2, z2_dot, in_contact, weighted_sum):
        out = []
        n = len(z1)
        if n == 0 or sweep_id == 0 or sweep_id in self._done:
            return out
        if self.sweep is None or sweep_id != self.sweep.sweep_id:
            out += self.finish()
            self._start(sweep_id)
        if t0 > self.sweep.end_time:
            return out + self.finish()
        t = t0 + np.arange(n) / fs
        f, phase, peak = self._lookup(t)
        z1, z2 = np.asarray(z1, float), np.asarray(z2, float)
        if f.any() and self._full_drive(peak):
            _, jumps = self.envelope.update(t, f, z1, z2,
                                            in_contact=np.asarray(in_contact) > 0)
            out += [('jump', j) for j in jumps]
        self.sweep.t.append(t)
        self.sweep.weighted_sum.append(np.asarray(weighted_sum, float))
        self.sweep.f.append(f)
        self.sweep.phase.append(phase)
        out += self._dwell(t, f, phase, z2, np.asarray(z2_dot, float))
        if t[-1] >= self.sweep.end_time:
            out += self.finish()
        return out

    # --- sweeps -----------------------------------------------------------------------------

    def _start(self, sweep_id):
        self.sweep = SweepRecord(sweep_id)
        pending = self._pending_end
        if pending is not None and pending[0] == sweep_id:
            self.sweep.end_time = pending[1]
        self.envelope = SweepEnvelope(
            cycles_per_point=self.cycles_per_point, jump_ratio=self.jump_ratio,
            window_points=max(1, round(JUMP_WINDOW_CYCLES / self.cycles_per_point)),
            holdoff_points=round(JUMP_HOLDOFF_CYCLES / self.cycles_per_point))
        self.dwell_freq = None

    def response(self):
        """The current sweep's frequency response as arrays (Hz, nondimensional, m)."""
        pts = self.envelope.points if self.envelope is not None else []
        f = np.array([p.frequency for p in pts])
        return {
            'sweep_id': self.sweep.sweep_id if self.sweep else 0,
            'frequency': f, 'omega': 2 * np.pi * f / self.omega_s,
            'amplitude_z1': np.array([p.amplitude['z1'] for p in pts]),
            'amplitude_z2': np.array([p.amplitude['z2'] for p in pts]),
            'contact_loss_fraction': np.array([p.loss_fraction for p in pts]),
            'direction': ('down' if f.size > 1 and f[-1] < f[0] else 'up'),
        }

    def flush(self):
        """Analyse the state blocks still waiting for drive (end of the data)."""
        out = []
        while self._pending_states:
            out += self._analyse(*self._pending_states.popleft())
        return out

    def finish(self):
        """Close the current sweep: final response, last jumps, QC. Returns outputs."""
        if self.sweep is None:
            return []
        out = [('jump', j) for j in self.envelope.finish()]
        out += self._end_dwell()
        out.append(('response_complete', self.response()))
        summary = self._qc()
        if summary is not None:
            out.append(('qc', summary))
        self._done.add(self.sweep.sweep_id)
        self.sweep = None
        return out

    def _qc(self):
        if not self.sweep.t:
            return None
        t = np.concatenate(self.sweep.t)
        g = np.concatenate(self.sweep.weighted_sum)
        fs = 1.0 / np.median(np.diff(t)) if t.size > 1 else 0.0
        f = np.concatenate(self.sweep.f)
        phase = np.concatenate(self.sweep.phase)
        try:
            result = qc.sweep_qc(g, phase, f, fs, window=QC_WINDOW)
            summary = result.summary()
        except ValueError as e:
            return {'sweep_id': self.sweep.sweep_id, 'error': str(e)}
        summary.update(sweep_id=self.sweep.sweep_id, duration=float(t[-1] - t[0]),
                       frequency=result.freq, fundamental=result.fundamental,
                       phase_error=result.phase_error_deg, thd=result.thd_percent)
        return summary

    # --- stepped-sine dwells ----------------------------------------------------------------

    def _lookup(self, t):
        """Drive frequency [Hz] and phase [rad] at times ``t``, from the blocks covering them."""
        lo, hi = t[0], t[-1]
        chunks = [c for c in self._drive if c[2] >= lo - 1.0 / c[1] and c[0] <= hi + 1.0 / c[1]]
        if not chunks:
            return np.zeros(t.size), np.zeros(t.size), math.nan
        tt = np.concatenate([c[0] + np.arange(len(c[3])) / c[1] for c in chunks])
        f = np.concatenate([c[3] for c in chunks])
        ph = np.concatenate([c[4] for c in chunks])
        order = np.argsort(tt, kind='stable')
        peaks = [c[5] for c in chunks if not math.isnan(c[5])]
        peak = max(peaks) if peaks else math.nan
        return np.interp(t, tt[order], f[order]), np.interp(t, tt[order], ph[order]), peak

    def _full_drive(self, amplitude):
        """False inside the sweep's tapers: the response follows the taper there, which
        would look like a jump. A block is in the start taper while the drive amplitude still
        grows from block to block, and in the end taper once it falls below
        :data:`TAPER_LEVEL` of the sweep's largest. Without an amplitude (NaN: no force or
        phase in the drive) every block counts."""
        if math.isnan(amplitude):
            return True
        rising = amplitude > self.sweep.last_amplitude * (1 + 1e-6)
        self.sweep.last_amplitude = amplitude
        self.sweep.peak = max(self.sweep.peak, amplitude)
        return not rising and amplitude >= TAPER_LEVEL * self.sweep.peak

    def _dwell(self, t, f, phase, z2, z2_dot):
        out = []
        steady = f[0] > 0 and np.ptp(f) <= DWELL_FREQ_RTOL * f[0]
        if not steady or (self.dwell_freq is not None and f[0] != self.dwell_freq):
            out += self._end_dwell()
        if not steady:
            return out
        if self.dwell_freq is None:
            self.dwell_freq = f[0]
            self.section.reset()
        y = np.column_stack([z2 / self.zs2, z2_dot / (self.zs2 * self.omega_s)])
        self.section.update(t, y, phase)
        return out

    def _end_dwell(self):
        if self.dwell_freq is None:
            return []
        f, self.dwell_freq = self.dwell_freq, None
        pts = self.section.points
        pts = pts[int(DWELL_TRANSIENT * len(pts)):] if len(pts) else pts
        if len(pts) < self.min_points:
            return []
        period = int(detect_period(pts, max_period=min(16, len(pts) // 2),
                                   rtol=self.tolerance))
        k = math.nan
        chaotic = False
        if len(pts) >= MIN_01_POINTS:
            k = float(zero_one_test(pts[:, 0]).K)
            chaotic = bool(is_chaotic(k)) and period == 0
        return [('section', {'frequency': f, 'omega': 2 * np.pi * f / self.omega_s,
                             'x2': pts[:, 0], 'x2_dot': pts[:, 1],
                             'z2': pts[:, 0] * self.zs2,
                             'z2_dot': pts[:, 1] * self.zs2 * self.omega_s,
                             'period': period, 'chaotic': chaotic, 'chaos_k': k,
                             'tolerance': self.tolerance})]
