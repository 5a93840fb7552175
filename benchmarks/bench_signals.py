"""Throughput of the signal cores for one 20 s field-test sweep (run: python bench_signals.py).

Times the sweep generator in 10 ms blocks at 10 kHz, the two accelerometer channels at
10 kHz -> 2 kHz, and the per-sweep QC at 2 kHz, and prints each as a multiple of real time.
"""
import time

import numpy as np

from vibrator_analysis import qc
from vibrator_sim.excitation import sweep as sw
from vibrator_sim.sensors import accelerometer as ac


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main():
    fs, block = 10000.0, 100
    spec = sw.linear_sweep()           # 3-120 Hz, 20 s, 99.6 kN, 0.25 s tapers
    blocks, t_gen = timed(lambda: [b for _, b in sw.iter_blocks(spec, fs, block)])
    force = np.concatenate([b.force for b in blocks])
    accs = [ac.Accelerometer(ac.AccelerometerSpec(seed=s)) for s in (1, 2)]

    def run_accels():
        outs = [[], []]
        for k in range(0, len(force), block):
            for ch, acc in enumerate(accs):
                outs[ch].append(acc.process(force[k:k + block] / (5905.0, 1923.0)[ch]))
        return outs
    outs, t_acc = timed(run_accels)
    pilot = sw.generate_sweep(spec, 2000.0)
    a1 = np.concatenate([o.ideal for o in outs[0]])
    _, t_qc = timed(lambda: qc.sweep_qc(a1 * 5905.0, pilot.phase[:len(a1)],
                                        pilot.inst_freq[:len(a1)], 2000.0))
    dur = spec.duration
    for name, t in (('sweep generator, 100-sample blocks', t_gen),
                    ('2 accelerometers, 100-sample blocks', t_acc),
                    ('sweep QC (end of sweep)', t_qc)):
        print(f'{name:40s} {t * 1e3:8.1f} ms for {dur:.0f} s  ({dur / t:7.1f} x real time)')


if __name__ == '__main__':
    main()
