"""A stop request keeps the drive continuous wherever it lands (core SweepSequence, no ROS)."""
import numpy as np
import pytest

from vibrator_sim.excitation import sweep as sw
from vibrator_sim.excitation.sequence import Signal, SweepSequence

FS, BLOCK, TAPER = 10000.0, 200, 0.2


def run_with_stop(source, stop_after):
    """Concatenated force of a sequence stopped once ``stop_after`` samples were handed out."""
    seq = SweepSequence(source, FS, BLOCK, taper=TAPER)
    out = []
    while not seq.done:
        if sum(map(len, out)) >= stop_after and seq._stop_at is None:
            seq.stop()
        out.append(seq.next_block().force)
    return np.concatenate(out)


@pytest.mark.parametrize('stop_after', [17000, 19000, 19800])   # block boundaries
def test_stop_of_a_replay_ramps_from_full_force(stop_after):
    # A constant recorded force: the stop must ramp it down as (1 + cos(pi k / Ns)) / 2 from
    # the first sample not yet handed out, also when fewer than Ns samples remain.
    n = 20001
    sig = Signal(np.ones(n), np.zeros(n), np.zeros(n), FS)
    force = run_with_stop(sig, stop_after)
    ns = int(round(TAPER * FS))
    assert len(force) == min(n, stop_after + ns)
    np.testing.assert_array_equal(force[:stop_after], 1.0)
    k = np.arange(len(force) - stop_after)
    np.testing.assert_allclose(force[stop_after:], 0.5 * (1 + np.cos(np.pi * k / ns)),
                               rtol=0, atol=1e-15)
    # Continuous: no step larger than the cosine ramp's steepest, pi / (2 Ns).
    assert np.max(np.abs(np.diff(force))) <= np.pi / (2 * ns) * (1 + 1e-9)


def test_stop_inside_the_end_taper_of_a_sweep_is_continuous():
    spec = sw.linear_sweep(f_start=10.0, f_end=50.0, duration=2.0, amplitude=1.0,
                           taper_start=TAPER, taper_end=TAPER)
    full = sw.generate_sweep(spec, FS).force
    stop_after = 19000   # 0.1 s before the end, inside the 0.2 s end taper
    force = run_with_stop(spec, stop_after)
    # Before the stop: the sweep; after: the sweep times a ramp in [0, 1] that starts at 1.
    np.testing.assert_array_equal(force[:stop_after], full[:stop_after])
    assert len(force) == len(full)
    step_limit = np.max(np.abs(np.diff(full))) + np.pi / (2 * TAPER * FS)
    assert np.max(np.abs(np.diff(force))) <= step_limit
