"""Drive samples land on their own time, once, whatever the blocks; bad blocks are refused."""
import math

import numpy as np
import pytest

from vibrator_sim.realtime.drive_buffer import DriveBuffer

RATE = 1000.0


def signal(n):
    return np.sin(0.05 * np.arange(n)) * 1e4 + 3.0


def feed(buffer, x, cuts, start=0):
    edges = [0] + list(cuts) + [len(x)]
    for a, b in zip(edges[:-1], edges[1:]):
        assert buffer.insert((start + a) / RATE, RATE, x[a:b], first_sample_index=a).accepted


def test_any_cut_gives_the_same_samples():
    x = signal(500)
    outs = []
    for cuts in ([], [1, 2, 3, 250], [100, 200, 300, 400], list(range(7, 500, 37))):
        b = DriveBuffer(RATE)
        feed(b, x, cuts)
        outs.append(np.concatenate([b.take(n)[0] for n in (123, 200, 177)]))
    for out in outs:
        assert np.array_equal(out, x)


def test_blocks_arriving_out_of_order_are_placed_by_time_and_counted():
    x = signal(300)
    b = DriveBuffer(RATE)
    assert b.insert(200 / RATE, RATE, x[200:], first_sample_index=200).accepted
    r = b.insert(0.0, RATE, x[:200], first_sample_index=0)
    assert r.accepted and r.out_of_order
    assert b.counters.out_of_order_blocks == 1
    assert np.array_equal(b.take(300)[0], x)


def test_a_repeated_block_is_never_applied_twice():
    x = signal(100)
    b = DriveBuffer(RATE)
    b.insert(0.0, RATE, x)
    r = b.insert(0.0, RATE, 2 * x)
    assert r.duplicate_samples == 100 and b.counters.duplicate_samples == 100
    assert np.array_equal(b.take(100)[0], x)


def test_late_samples_are_dropped_and_counted():
    x = signal(100)
    b = DriveBuffer(RATE)
    b.take(30)
    r = b.insert(0.0, RATE, x)
    assert r.accepted and r.late_samples == 30
    assert b.counters.late_blocks == 1
    assert np.array_equal(b.take(70)[0], x[30:])


@pytest.mark.parametrize('t0,rate,force,reason', [
    (0.0, RATE, [1.0, math.nan], 'non-finite'),
    (0.0, RATE, [1.0, math.inf], 'non-finite'),
    (0.0, -RATE, [1.0, 2.0], 'sample_rate'),
    (0.0, 0.0, [1.0, 2.0], 'sample_rate'),
    (0.0, RATE, [1.0, 2e6], 'force'),
    (1e6, RATE, [1.0, 2.0], 'time jump'),
    (-1e6, RATE, [1.0, 2.0], 'time jump'),
    (0.0, RATE, [], 'shape'),
])
def test_bad_blocks_are_rejected_with_a_reason(t0, rate, force, reason):
    b = DriveBuffer(RATE, capacity_s=10.0, max_force=1e6)
    r = b.insert(t0, rate, force)
    assert not r.accepted and r.reason.startswith(reason)
    assert b.counters.rejected_blocks == 1 and b.counters.reasons
    assert not b.active and b.available(1) is False


def test_per_sample_arrays_must_match_the_force():
    b = DriveBuffer(RATE)
    r = b.insert(0.0, RATE, [1.0, 2.0, 3.0], companions=([10.0, 11.0], []))
    assert not r.accepted and r.reason.startswith('shape') and b.counters.rejected_blocks == 1
    assert b.insert(0.0, RATE, [1.0, 2.0], companions=([10.0, 11.0], [])).accepted


@pytest.mark.parametrize('policy,expected', [('zero', 0.0), ('hold', 7.0)])
def test_gap_policy_fills_and_counts_only_inside_a_stream(policy, expected):
    b = DriveBuffer(RATE, gap_policy=policy)
    force, _, gaps = b.take(10)
    assert gaps.all() and np.all(force == 0.0) and b.counters.gap_samples == 0
    b.insert(10 / RATE, RATE, np.full(5, 7.0))
    b.insert(20 / RATE, RATE, np.full(5, 7.0), ends_stream=True)
    force, _, gaps = b.take(20)
    assert np.array_equal(gaps, np.r_[np.zeros(5), np.ones(5), np.zeros(5), np.ones(5)] > 0)
    assert np.all(force[5:10] == expected)
    assert b.counters.gap_samples == 5          # the 5 after the end marker do not count
    assert not b.active


def test_a_block_sent_ahead_of_time_leaves_no_counted_gap():
    b = DriveBuffer(RATE)
    b.insert(0.5, RATE, np.ones(10), ends_stream=True)    # 0.5 s ahead
    force, _, gaps = b.take(600)
    assert gaps[:500].all() and not gaps[500:510].any()
    assert b.counters.gap_samples == 0 and not b.active


def test_a_slower_drive_is_interpolated_onto_the_grid_across_blocks():
    """A linear ramp at 1/4 of the rate is reproduced exactly, including between blocks."""
    b = DriveBuffer(RATE)
    fs = RATE / 4
    t = np.arange(40) / fs
    ramp = 100.0 * t
    b.insert(0.0, fs, ramp[:20])
    b.insert(20 / fs, fs, ramp[20:])
    n = int(t[-1] * RATE) + 1
    force, _, gaps = b.take(n)
    assert not gaps.any()
    np.testing.assert_allclose(force, 100.0 * np.arange(n) / RATE, rtol=0, atol=1e-9)
