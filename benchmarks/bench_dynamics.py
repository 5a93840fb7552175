"""Benchmarks of the TDOF dynamics core (``python benchmarks/bench_dynamics.py``).

1. Batch integrator against scipy ``solve_ivp`` run one Omega at a time, on a 200-value Omega
   sweep of 240 forcing periods each, at matched accuracy (both checked against a tight
   reference; the maximum difference is printed). By default ``solve_ivp`` is timed on an
   evenly spaced subset of the sweep and scaled to 200 (``--ivp-all`` times all of them).
2. Real-time stepper throughput in steps per second and as a multiple of real time at the
   default internal rate, against a pure-Python loop of the same scheme.
3. The stepper's error at its default rate on a forced case with contact loss, with and
   without locating the crossing, and its error versus the internal rate.

Ratios are against baselines measured in the same run; nothing here asserts a time.
Results are written to ``docs/performance.md`` by hand (section "Dynamics core").
"""
import argparse
import math
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path[:0] = [os.path.join(ROOT, 'src', 'vibrator_sim'),
                os.path.join(ROOT, 'src', 'vibrator_analysis')]

from vibrator_sim.dynamics import params as P  # noqa: E402
from vibrator_sim.dynamics.batch import integrate_batch  # noqa: E402
from vibrator_sim.dynamics.reference import solve_reference_dim, solve_reference_nd  # noqa: E402
from vibrator_sim.dynamics.stepper import (COL_Z1, COL_Z1_DOT, COL_Z2, COL_Z2_DOT,  # noqa: E402
                                           RealTimeStepper)

CONFIG = os.path.join(ROOT, 'config', 'field_test.yaml')


def machine():
    model = platform.processor() or 'unknown'
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            for line in f:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return f'nproc = {os.cpu_count()}, CPU = {model}, Python {platform.python_version()}'


def sweep_case(nd):
    """Paper Fig. 10 setting (xi1 = 0.01, xi2 = 0.05, Y = 0.3178) on the roughest ground."""
    return nd.replace(xi1=0.01, xi2=0.05, n=2.333)


def bench_batch(nd, args):
    Om = np.linspace(0.5, 1.5, args.omegas)
    periods, spp = args.periods, args.spp
    kw = dict(Omega=Om, Y=nd.Y, n=nd.n, xi1=nd.xi1, xi2=nd.xi2, u=nd.u, r=nd.r)
    integrate_batch(dict(kw, Omega=Om[:1]), np.zeros(4), 2, spp, method=args.method)  # compile
    t0 = time.perf_counter()
    bat = integrate_batch(kw, np.zeros(4), periods, spp, method=args.method)
    t_batch = time.perf_counter() - t0
    idx = np.arange(Om.size) if args.ivp_all else np.unique(
        np.linspace(0, Om.size - 1, args.ivp_subset).round().astype(int))
    t_ivp = 0.0
    diff = 0.0
    err_b = err_i = 0.0
    for j, i in enumerate(idx):
        T = 2 * np.pi / Om[i]
        tk = np.arange(periods + 1) * T
        t0 = time.perf_counter()
        ivp = solve_reference_nd(nd, np.zeros(4), (0.0, tk[-1]), tk, Omega=Om[i],
                                 rtol=args.ivp_rtol, atol=args.ivp_rtol * 1e-2)
        t_ivp += time.perf_counter() - t0
        amp = np.max(np.abs(ivp.y[:, 2]))
        diff = max(diff, np.max(np.abs(ivp.y[:, 2] - bat.strobe[i, :, 2])) / amp)
        if j < args.tight:
            tight = solve_reference_nd(nd, np.zeros(4), (0.0, tk[-1]), tk, Omega=Om[i],
                                       rtol=1e-12, atol=1e-14)
            err_b = max(err_b, np.max(np.abs(tight.y[:, 2] - bat.strobe[i, :, 2])) / amp)
            err_i = max(err_i, np.max(np.abs(tight.y[:, 2] - ivp.y[:, 2])) / amp)
    t_ivp_all = t_ivp * Om.size / idx.size
    print(f'[batch] {Om.size} Omegas in [0.5, 1.5] x {periods} periods, n = {nd.n}, '
          f'Y = {nd.Y}, xi1 = {nd.xi1}, xi2 = {nd.xi2}, model exact')
    print(f'  batch {args.method.upper()}, {spp} steps/period: {t_batch:.3f} s '
          f'({Om.size * periods * spp / t_batch / 1e6:.2f} M steps/s), '
          f'contact crossings in {int(np.sum(bat.crossings > 0))} of {Om.size} runs')
    print(f'  solve_ivp DOP853 rtol {args.ivp_rtol:g}, one Omega at a time: {t_ivp:.2f} s for '
          f'{idx.size} runs -> {t_ivp_all:.1f} s for {Om.size}'
          f'{"" if args.ivp_all else " (scaled)"}')
    print(f'  ratio solve_ivp / batch = {t_ivp_all / t_batch:.0f}x')
    print(f'  max |x2_batch - x2_ivp| over strobe samples = {diff:.2e} of the x2 amplitude')
    print(f'  against a rtol 1e-12 reference on {min(args.tight, idx.size)} Omegas: batch '
          f'{err_b:.2e}, solve_ivp {err_i:.2e}')


def python_rk4_steps(nd, N, h):
    """Pure-Python RK4 of the same equations (exact model, in contact), the baseline."""
    u, n, xi1, xi2, r = nd.u, nd.n, nd.xi1, nd.xi2, nd.r

    def acc(x1, v1, x2, v2, p):
        b = x2 + 1.0
        hh = ((b if b > 0.0 else 0.0) ** n - 1.0) / n
        d = x1 - x2
        return (-2 * xi1 * (v1 - v2) - r * d - p / (u * n),
                -2 * (u * xi1 + xi2) * v2 + 2 * u * xi1 * v1 - hh + u * r * d + p / n)
    x1 = v1 = x2 = v2 = 0.0
    hh = h / 2
    for i in range(N):
        p = 0.1 * math.sin(0.01 * i)
        a1, b1 = acc(x1, v1, x2, v2, p)
        y1, w1, y2, w2 = x1 + hh * v1, v1 + hh * a1, x2 + hh * v2, v2 + hh * b1
        a2, b2 = acc(y1, w1, y2, w2, p)
        z1, q1, z2, q2 = x1 + hh * w1, v1 + hh * a2, x2 + hh * w2, v2 + hh * b2
        a3, b3 = acc(z1, q1, z2, q2, p)
        s1, g1, s2, g2 = x1 + h * q1, v1 + h * a3, x2 + h * q2, v2 + h * b3
        a4, b4 = acc(s1, g1, s2, g2, p)
        x1, v1, x2, v2 = (x1 + h / 6 * (v1 + 2 * w1 + 2 * q1 + g1),
                          v1 + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4),
                          x2 + h / 6 * (v2 + 2 * w2 + 2 * q2 + g2),
                          v2 + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4))
    x = (x1, v1, x2, v2)
    return x


def bench_stepper(p, nd, args):
    rate = 10000.0
    block = 500  # 50 ms blocks, the simulator's block_period
    seconds = args.seconds
    t = np.arange(1, int(rate * seconds) + 1) / rate
    # A 3-120 Hz linear sweep at the field-test amplitude (loses contact at resonance).
    f0, f1 = 3.0, 120.0
    drive = p.F * np.sin(2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / seconds * t * t))
    print(f'[stepper] {seconds:g} s of a {f0:g}-{f1:g} Hz sweep, F = {p.F:g} N, blocks of '
          f'{block} samples')
    for sub in (1, 2, 4):
        st = RealTimeStepper(p, rate_hz=rate, substeps=sub)
        buf = np.empty((block, 11))
        st.advance(drive[:block], out=buf)  # compile
        st.reset()
        t0 = time.perf_counter()
        for k in range(0, drive.size, block):
            st.advance(drive[k:k + block], out=buf)
        el = time.perf_counter() - t0
        sps = drive.size * sub / el
        print(f'  rate 10 kHz, substeps {sub}: {sps / 1e6:.2f} M RK4 steps/s, '
              f'{seconds / el:.0f}x real time; crossings {st.crossings}')
    N = 20000
    t0 = time.perf_counter()
    python_rk4_steps(nd, N, nd.omega_s / rate)
    el = time.perf_counter() - t0
    print(f'  pure-Python RK4 baseline: {N / el / 1e3:.0f} k steps/s = {N / el / rate:.1f}x '
          'real time at 10 kHz')


def bench_stepper_error(p, nd, args):
    """Error of the stepper against the event-located reference, forced case with loss."""
    case = sweep_case(nd).replace(Y=0.5)
    q = P.to_dimensional(case, m2=p.m2, Ft=p.Ft)
    w = 0.9 * case.omega_s
    Tend = 0.5
    tg = np.arange(1, 501) * 1e-3
    ref = solve_reference_dim(q, np.zeros(4), (0.0, Tend), tg, omega=w, rtol=1e-12,
                              atol=1e-18)
    scale = np.max(np.abs(ref.y), axis=0)
    print(f'[kink] forced case n = {case.n}, Y = {case.Y}, Omega = 0.9, xi1 = {case.xi1}, '
          f'xi2 = {case.xi2}: {len(ref.events)} surface crossings in {Tend} s')
    for rate in (2000.0, 5000.0, 10000.0, 20000.0, 40000.0):
        row = []
        for loc, interp in ((True, 'linear'), (False, 'linear'), (True, 'quadratic')):
            st = RealTimeStepper(q, rate_hz=rate, locate_contact=loc, drive_interp=interp)
            st.reset(drive=[q.F * np.sin(-w / rate), 0.0])  # the sine's past, for the parabola
            k = int(rate / 1000)
            tt = np.arange(1, int(rate * Tend) + 1) / rate
            out = st.advance(q.F * np.sin(w * tt))
            got = out[k - 1::k][:, [COL_Z1, COL_Z1_DOT, COL_Z2, COL_Z2_DOT]]
            row.append(np.max(np.abs(got - ref.y) / scale))
        print(f'  stepper {rate / 1e3:5.1f} kHz, max error / amplitude: linear drive, located '
              f'{row[0]:.2e}; linear, stepped over {row[1]:.2e}; quadratic, located {row[2]:.2e}')
    # Integration error alone (drive evaluated exactly at the stages): the batch kernel.
    periods = 20
    T = 2 * np.pi / 0.9
    tk = np.arange(periods + 1) * T
    ref_nd = solve_reference_nd(case, np.zeros(4), (0.0, tk[-1]), tk, Omega=0.9, rtol=1e-12,
                                atol=1e-14)
    amp = np.max(np.abs(ref_nd.y), axis=0)
    kw = dict(Omega=0.9, Y=case.Y, n=case.n, xi1=case.xi1, xi2=case.xi2, u=case.u, r=case.r)
    print(f'[kink] same case, nondimensional, exact sine drive, {periods} periods, '
          f'{len(ref_nd.events)} crossings; steps/period (rate at Omega = 0.9):')
    for spp in (64, 128, 256, 512, 1024):
        row = []
        for loc in (True, False):
            b = integrate_batch(kw, np.zeros(4), periods, spp, locate_contact=loc)
            row.append(np.max(np.abs(b.strobe[0] - ref_nd.y) / amp))
        rate = spp * 0.9 * case.omega_s / (2 * np.pi)
        print(f'  {spp:5d} ({rate / 1e3:5.1f} kHz): located {row[0]:.2e}, stepped over '
              f'{row[1]:.2e}')


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--omegas', type=int, default=200)
    ap.add_argument('--periods', type=int, default=240)
    ap.add_argument('--method', choices=('rk4', 'rk8'), default='rk8', help='batch method')
    ap.add_argument('--spp', type=int, default=24, help='batch steps per period')
    ap.add_argument('--ivp-rtol', type=float, default=1e-8)
    ap.add_argument('--ivp-subset', type=int, default=20)
    ap.add_argument('--ivp-all', action='store_true')
    ap.add_argument('--tight', type=int, default=4, help='Omegas checked against rtol 1e-12')
    ap.add_argument('--seconds', type=float, default=10.0, help='stepper sweep length [s]')
    args = ap.parse_args(argv)
    print(machine())
    values = P.load_field_test(CONFIG)
    p = P.dimensional_from_field_test(values)
    nd = P.nondimensional_from_values(values)
    bench_batch(sweep_case(nd), args)
    bench_stepper(p, nd, args)
    bench_stepper_error(p, nd, args)
    return 0


if __name__ == '__main__':
    sys.exit(main())
