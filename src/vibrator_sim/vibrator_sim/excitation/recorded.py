"""Load a recorded drive for replay: a CSV of (t, force), or the DriveBlocks of an MCAP bag.

CSV: read with :func:`vibrator_sim.excitation.replay.read_force_csv` and resampled to the
simulator's rate with :func:`~vibrator_sim.excitation.replay.resample_to_rate` (polyphase for a
uniform input with a rational rate ratio, else a cubic spline; see that module). Frequency
and phase are unknown and set to 0.

MCAP (a ``.mcap`` file or a bag directory written by this project's recorder): the
``DriveBlock`` messages of one topic are decoded from their embedded ``ros2msg`` schema
(``mcap_ros2``, no ROS needed), stitched on their sample grid (gaps zero-filled, duplicates
dropped, both reported) and resampled if their rate differs. Force, frequency and phase are
kept.
"""
import glob
import os

import numpy as np

from vibrator_sim.excitation import replay
from vibrator_sim.excitation.sequence import Signal


def _mcap_file(path):
    if os.path.isdir(path):
        files = sorted(glob.glob(os.path.join(path, '*.mcap')))
        if not files:
            raise ValueError(f'{path}: no .mcap file in this bag directory')
        return files[0]
    return path


def read_drive_blocks(path, topic='/drive'):
    """Return the decoded DriveBlocks of ``topic`` as ``(t0, fs, force, frequency, phase)``."""
    return [(t0_ns * 1e-9, *rest) for t0_ns, *rest in _read_blocks_ns(path, topic)]


def _read_blocks_ns(path, topic):
    """As :func:`read_drive_blocks`, with ``t0`` as integer nanoseconds: a float of wall-clock
    seconds (~1.8e9 s) resolves only 0.24 us, which would put blocks off their sample grid
    and make a uniform recording look jittered to the resampler."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    blocks = []
    with open(_mcap_file(path), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(topics=[topic]):
            t = msg.first_sample_time
            blocks.append((t.sec * 1_000_000_000 + t.nanosec, float(msg.sample_rate),
                           np.asarray(msg.force, float), np.asarray(msg.frequency, float),
                           np.asarray(msg.phase, float)))
    if not blocks:
        raise ValueError(f'{path}: no messages on topic {topic!r}')
    return blocks


def load_signal(path, fs, topic='/drive'):
    """Load a recorded drive at rate ``fs`` [Hz]; returns ``(Signal, report text)``."""
    if not os.path.exists(path):
        raise ValueError(f"replay file {path!r} does not exist")
    if path.lower().endswith('.csv'):
        t, force = replay.read_force_csv(path)
        r = replay.resample_to_rate(t, force, fs)
        n = len(r.force)
        return (Signal(r.force, np.zeros(n), np.zeros(n), fs),
                f'{path}: {len(t)} CSV samples -> {n} samples at {fs:g} Hz ({r.method})')
    # Times relative to the first block (exact in integer ns), so that they keep full
    # precision as floats; the replayed Signal starts at its first sample anyway.
    blocks = _read_blocks_ns(path, topic)
    ns0 = blocks[0][0]
    blocks = [((t0_ns - ns0) * 1e-9, *rest) for t0_ns, *rest in blocks]
    parts = {}
    for k, name in ((2, 'force'), (3, 'frequency'), (4, 'phase')):
        parts[name] = replay.stitch_blocks(
            [(b[0], b[1], b[k] if len(b[k]) == len(b[2]) else np.zeros(len(b[2])))
             for b in blocks])
    st = parts['force']
    force, freq, phase = st.force, parts['frequency'].force, parts['phase'].force
    method = 'as recorded'
    if st.fs != fs:
        t = st.t0 + np.arange(len(force)) / st.fs
        force = replay.resample_to_rate(t, force, fs).force
        n = len(force)
        tt = st.t0 + np.arange(n) / fs
        freq = np.interp(tt, t, freq)
        phase = np.interp(tt, t, phase)
        method = f'resampled from {st.fs:g} Hz'
    report = (f'{path}: {len(blocks)} DriveBlocks on {topic}, {len(force)} samples ({method}); '
              f'gap samples {st.report.n_gap_samples}, dropped {st.report.n_dropped_samples}')
    return Signal(force, freq, phase, fs), report
