"""Count lost, late and duplicated messages from the publishers' sequence or sample indices.

A recorder that must report "no loss" compares what it received with what was published. The
simulator's messages carry a running index per stream (a sample index, or the publisher's
sequence number), so the published count is implied: every index from the first one seen to
the highest one seen was published. For each stream key (a topic, or a topic and publisher):

* ``expected`` = highest - first + 1 indices were published in the span observed;
* ``received`` counts distinct indices that arrived;
* ``missing`` = expected - received: indices never seen (so far);
* ``late`` counts arrivals below the highest index that filled a gap (reordering);
* ``duplicates`` counts arrivals of an index already received.

Gaps are remembered individually, up to ``max_tracked_gaps`` per stream, so that a late
arrival can be recognised; beyond that the oldest remembered gaps are forgotten, and a late
arrival for a forgotten gap counts as a duplicate (``missing`` then over-counts by the same
number). DDS "reliable" delivery is in order per publisher, so with it ``late`` stays 0 and the
counts are exact. A message that arrives before ``first`` (which only reordering can cause) is
treated as a new start of the span.
"""
from collections import OrderedDict
from dataclasses import dataclass


@dataclass(frozen=True)
class StreamCounts:
    """Counts for one stream; see the module docstring for the definitions."""

    first: int
    highest: int
    received: int
    duplicates: int
    late: int

    @property
    def expected(self):
        return self.highest - self.first + 1

    @property
    def missing(self):
        return self.expected - self.received


class _Stream:
    __slots__ = ('first', 'highest', 'received', 'duplicates', 'late', 'gaps', 'forgotten')

    def __init__(self, index):
        self.first = index
        self.highest = index
        self.received = 1
        self.duplicates = 0
        self.late = 0
        self.gaps = OrderedDict()  # start -> end (inclusive) of each remembered gap
        self.forgotten = 0


class SequenceTracker:
    """Track per-stream indices and count what is missing.

    Parameters
    ----------
    max_tracked_gaps : int, default 4096
        Gaps remembered per stream to recognise late arrivals.
    """

    def __init__(self, max_tracked_gaps=4096):
        if isinstance(max_tracked_gaps, bool) or not isinstance(max_tracked_gaps, int) \
                or max_tracked_gaps < 0:
            raise ValueError(f'max_tracked_gaps = {max_tracked_gaps!r} is out of range: '
                             'must be an int >= 0')
        self.max_tracked_gaps = max_tracked_gaps
        self._streams = {}

    def observe(self, key, index):
        """Record the arrival of ``index`` on stream ``key``; return the new gap size (>= 0).

        Parameters
        ----------
        key : hashable
            Stream identity, e.g. the topic name.
        index : int
            The message's sample or sequence index (>= 0).

        Returns
        -------
        int
            Number of indices skipped by this arrival (0 if it was the next one, late or a
            duplicate).
        """
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f'index = {index!r} is out of range: must be an int >= 0')
        stream = self._streams.get(key)
        if stream is None:
            self._streams[key] = _Stream(index)
            return 0
        if index == stream.highest + 1:
            stream.highest = index
            stream.received += 1
            return 0
        if index > stream.highest + 1:
            gap = index - stream.highest - 1
            stream.gaps[stream.highest + 1] = index - 1
            while len(stream.gaps) > self.max_tracked_gaps:
                stream.gaps.popitem(last=False)
                stream.forgotten += 1
            stream.highest = index
            stream.received += 1
            return gap
        if index < stream.first:
            # Reordering before the first arrival: extend the span downwards.
            if stream.first - index > 1:
                stream.gaps[index + 1] = stream.first - 1
            stream.first = index
            stream.received += 1
            stream.late += 1
            return 0
        if self._fill_gap(stream, index):
            stream.received += 1
            stream.late += 1
        else:
            stream.duplicates += 1
        return 0

    @staticmethod
    def _fill_gap(stream, index):
        for start, end in stream.gaps.items():
            if start <= index <= end:
                del stream.gaps[start]
                if start < index:
                    stream.gaps[start] = index - 1
                if index < end:
                    stream.gaps[index + 1] = end
                return True
        return False

    def counts(self, key):
        """Return the :class:`StreamCounts` of ``key`` (KeyError if never observed)."""
        s = self._streams[key]
        return StreamCounts(first=s.first, highest=s.highest, received=s.received,
                            duplicates=s.duplicates, late=s.late)

    def summary(self):
        """Return ``{key: StreamCounts}`` for every stream observed."""
        return {key: self.counts(key) for key in self._streams}

    @property
    def total_missing(self):
        """Missing messages summed over all streams."""
        return sum(c.missing for c in self.summary().values())
