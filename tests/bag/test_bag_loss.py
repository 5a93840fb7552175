"""Loss counting from sequence indices, checked against set arithmetic on random streams."""
import numpy as np
import pytest

from vibrator_sim.bag.loss import SequenceTracker


def oracle(arrivals):
    """Counts computed directly from the list of arrived indices."""
    seen = set()
    late = duplicates = 0
    highest = None
    for index in arrivals:
        if index in seen:
            duplicates += 1
        elif highest is not None and index < highest:
            late += 1
        seen.add(index)
        highest = index if highest is None else max(highest, index)
    expected = max(arrivals) - min(arrivals) + 1
    return {'received': len(seen), 'expected': expected, 'missing': expected - len(seen),
            'duplicates': duplicates, 'late': late}


@pytest.mark.parametrize('seed', range(6))
def test_random_loss_reorder_and_duplicates_match_set_arithmetic(seed):
    rng = np.random.default_rng(seed)
    published = np.arange(5, 2005)
    kept = published[rng.random(published.size) > 0.05 * seed]
    arrivals = list(int(i) for i in kept)
    for _ in range(10 * seed):  # local reordering: swap neighbours
        k = int(rng.integers(0, len(arrivals) - 1))
        arrivals[k], arrivals[k + 1] = arrivals[k + 1], arrivals[k]
    for _ in range(5 * seed):  # duplicates
        k = int(rng.integers(0, len(arrivals)))
        arrivals.insert(k + 1, arrivals[k])
    tracker = SequenceTracker(max_tracked_gaps=10_000)
    for index in arrivals:
        tracker.observe('/sim/state', index)
    counts = tracker.counts('/sim/state')
    expected = oracle(arrivals)
    assert {k: getattr(counts, k) for k in expected} == expected
    assert tracker.total_missing == expected['missing']


def test_in_order_stream_with_a_gap():
    tracker = SequenceTracker()
    assert [tracker.observe('a', i) for i in [0, 1, 2, 6, 7]] == [0, 0, 0, 3, 0]
    assert tracker.observe('b', 100) == 0
    a = tracker.counts('a')
    assert (a.expected, a.received, a.missing, a.late, a.duplicates) == (8, 5, 3, 0, 0)
    assert tracker.counts('b').missing == 0
    assert tracker.total_missing == 3


def test_forgotten_gaps_count_late_arrivals_as_duplicates():
    tracker = SequenceTracker(max_tracked_gaps=1)
    for i in [0, 2, 4]:  # two gaps, only the newest (3) remembered
        tracker.observe('a', i)
    tracker.observe('a', 1)
    tracker.observe('a', 3)
    c = tracker.counts('a')
    assert (c.received, c.duplicates, c.late, c.missing) == (4, 1, 1, 1)


def test_validation():
    with pytest.raises(ValueError, match='index = -1'):
        SequenceTracker().observe('a', -1)
    with pytest.raises(ValueError, match='max_tracked_gaps'):
        SequenceTracker(max_tracked_gaps=-2)
