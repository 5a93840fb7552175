"""Phase-lock controller closed around linear plants whose phase lag is known exactly."""
from dataclasses import replace
import math

import numpy as np
import pytest
from scipy import signal

from vibrator_analysis import phase_lock as pl
from vibrator_sim.excitation import sweep as sw

FS = 2000.0
NB = 50   # samples per block (25 ms)


class DelayPlant:
    """Ground force = gain * drive delayed by `delay` samples (streaming)."""

    def __init__(self, delay, gain, past=None):
        self.buf = np.zeros(delay) if past is None else np.asarray(past, dtype=float)
        self.gain = gain

    def __call__(self, x):
        y = np.concatenate([self.buf, x])
        self.buf = y[len(x):]
        return self.gain * y[:len(x)]


def run_constant_frequency(plant, n_blocks, f=40.0, amp=1e5, params=None):
    ctl = pl.PhaseLockController(params or pl.PhaseLockParams(fs=FS, k_amp=0.5))
    errs = []
    for k in range(n_blocks):
        idx = k * NB + np.arange(NB)
        phi = 2 * np.pi * f * idx / FS
        d = ctl.drive(phi, np.full(NB, amp))
        errs.append(ctl.measure(plant(d), np.full(NB, f)))
    return np.array(errs), ctl


def test_phase_error_converges_on_a_pure_delay():
    """Delay 7 samples at 40 Hz: open-loop lag 360 * 40 * 7 / 2000 = 50.4 deg."""
    # start in steady state: the plant's buffer holds the drive of the 7 samples before t = 0
    plant = DelayPlant(7, 0.6, past=1e5 * np.sin(2 * np.pi * 40.0 * np.arange(-7, 0) / FS))
    errs, ctl = run_constant_frequency(plant, 60)
    first = errs[~np.isnan(errs)][0]
    assert first == pytest.approx(-50.4, abs=1e-6)       # measured before any correction acts
    final = np.abs(errs[-10:])
    assert np.all(final < 0.01)
    # error magnitude falls block after block once the loop acts (monotone envelope)
    tail = np.abs(errs[~np.isnan(errs)])
    assert tail[20] < 0.1 * tail[0]
    assert ctl.state.psi == pytest.approx(math.radians(50.4), abs=1e-4)
    assert ctl.state.gain == pytest.approx(1 / 0.6, rel=1e-3)     # amplitude lock: Fg -> A_p


def test_relock_after_the_plant_changes():
    plant = DelayPlant(3, 1.0)
    ctl = pl.PhaseLockController(pl.PhaseLockParams(fs=FS, k_phase=0.7))
    errs = []
    for k in range(120):
        if k == 60:       # the ground changes: delay 3 -> 9 samples
            plant.buf = np.concatenate([np.zeros(6), plant.buf])
        idx = k * NB + np.arange(NB)
        d = ctl.drive(2 * np.pi * 25.0 * idx / FS, np.full(NB, 5e4))
        errs.append(ctl.measure(plant(d), np.full(NB, 25.0)))
    errs = np.array(errs)
    assert np.all(np.abs(errs[45:60]) < 0.01)
    assert np.max(np.abs(errs[60:66])) > 20.0          # 6 samples at 25 Hz = 27 deg
    assert np.all(np.abs(errs[-10:]) < 0.01)


def resonance(f0=40.0, zeta=0.3):
    w0 = 2 * np.pi * f0
    return signal.bilinear([w0 ** 2], [1, 2 * zeta * w0, w0 ** 2], FS)


def test_tracking_a_sweep_through_a_resonance():
    """A 10-80 Hz sweep through a 40 Hz, zeta 0.3 resonance: the open-loop lag runs from ~0
    to ~-150 deg; locked, the residual error is the plant's phase rate times the loop lag,
    largest at the resonance."""
    b, a = resonance()
    spec = sw.linear_sweep(f_start=10.0, f_end=80.0, duration=6.0, amplitude=1e5)
    ctl = pl.PhaseLockController(pl.PhaseLockParams(fs=FS, k_phase=0.5, k_amp=0.5))
    zi = np.zeros(len(a) - 1)
    errs, freqs = [], []
    for _, blk in sw.iter_blocks(spec, FS, NB):
        d = ctl.drive(blk.phase, spec.amplitude * sw.taper_envelope(spec, blk.t))
        y, zi = signal.lfilter(b, a, d, zi=zi)
        errs.append(ctl.measure(0.8 * y, blk.inst_freq))
        freqs.append(blk.inst_freq[-1])
    errs, freqs = np.array(errs), np.array(freqs)
    _, h = signal.freqz(b, a, worN=[10.0, 80.0], fs=FS)
    open_loop_span = abs(np.degrees(np.angle(h[1]) - np.angle(h[0])))
    assert open_loop_span > 100.0
    flat = (freqs > 20.0) & (freqs < 78.0)     # after acquisition (0.9 s), before the end taper
    assert np.max(np.abs(errs[flat])) < 6.5
    peak_f = freqs[flat][np.argmax(np.abs(errs[flat]))]
    assert 30.0 < peak_f < 50.0                       # largest where the plant phase turns
    # bound: |err| <~ |d theta/dt| * lag, lag = window/2 + block + block/k_phase = 0.125 s
    f = freqs[flat]
    dtheta_df = np.gradient(np.unwrap(np.angle(signal.freqz(b, a, worN=f, fs=FS)[1])), f)
    bound = np.degrees(np.abs(dtheta_df) * (70.0 / 6.0) * 0.125) + 0.5
    assert np.all(np.abs(errs[flat]) < bound)


def test_drive_is_continuous_when_the_correction_moves():
    st = pl.initial_state()
    st = replace(st, psi=1.0, gain=2.0)
    phi = 2 * np.pi * 10.0 * np.arange(NB) / FS
    st2, d = pl.drive_block(st, phi, np.full(NB, 1.0))
    _, d_again = pl.drive_block(st, phi, np.full(NB, 1.0))
    assert np.array_equal(d, d_again)                       # pure function of its inputs
    # psi and gain ramp from 0 and 1 to 1.0 and 2.0 across the block, ending exactly there
    assert d[-1] == pytest.approx(2.0 * math.sin(phi[-1] + 1.0), rel=1e-12)
    assert np.max(np.abs(np.diff(d))) < 2.0 * (2 * np.pi * 10 / FS + 1.0 / NB) + 1.0 / NB
    assert st2.psi_applied == 1.0 and st2.gain_applied == 2.0


def test_bad_input_and_misuse():
    with pytest.raises(ValueError, match='k_phase'):
        pl.PhaseLockParams(fs=FS, k_phase=0.0)
    with pytest.raises(ValueError, match='fs'):
        pl.PhaseLockParams(fs=-1.0)
    with pytest.raises(ValueError, match='gain_limits'):
        pl.PhaseLockParams(fs=FS, gain_limits=(2.0, 3.0))
    ctl = pl.PhaseLockController(pl.PhaseLockParams(fs=FS))
    ctl.drive(np.zeros(NB), np.ones(NB))
    with pytest.raises(RuntimeError, match='measure'):
        ctl.drive(np.zeros(NB), np.ones(NB))
    with pytest.raises(ValueError, match='ground_force'):
        ctl.measure(np.full(NB, np.nan), np.full(NB, 10.0))
    with pytest.raises(ValueError, match='ground_force'):
        ctl.measure(np.zeros(NB - 1), np.full(NB - 1, 10.0))
