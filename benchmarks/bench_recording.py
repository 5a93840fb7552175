"""Recorder, Rerun-bridge and live-analysis cost at the simulator's default rates, real time.

Runs simulator, sweep generator, recorder, Rerun bridge (``save`` mode) and the live
analysis node as installed
executables for one 20 s field-test sweep on the wall clock, and reports each process's CPU
use (psutil, user + system time over the run), the recorder's throughput and received/missing
blocks, and the bridge's lag behind the simulator (its ``/diagnostics``). The simulator's own
CPU use, measured in the same run, is the baseline the ratios refer to.

Usage: ``python benchmarks/bench_recording.py [--write-docs docs/performance.md]``.
"""
import argparse
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import psutil

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'tests'))

from perf_docs import replace_section  # noqa: E402
from ros_harness import executable, next_domain_id  # noqa: E402

SECTION = '## Recording and visualisation'


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--write-docs')
    args = parser.parse_args(argv)
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    domain = next_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    out = tempfile.mkdtemp(prefix='bench_recording_')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = Node('bench_probe', context=ctx)
    diag, lags = {}, []

    def on_diag(m):
        values = {kv.key: kv.value for kv in m.status[0].values}
        diag[m.status[0].name] = values
        if m.status[0].name.startswith('rerun_bridge') and values.get('lag_s'):
            lags.append(float(values['lag_s']))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 50)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)

    def start(pkg, exe, *params):
        return subprocess.Popen([executable(pkg, exe), '--ros-args', *sum(
            (['-p', p] for p in params), [])], env=env, cwd=out, stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT, start_new_session=True)
    procs = {
        'simulator': start('vibrator_sim', 'simulator'),
        'recorder': start('vibrator_sim', 'recorder', f'output_dir:={out}'),
        'rerun_bridge': start('vibrator_analysis', 'rerun_bridge', f'rrd_path:={out}/b.rrd'),
        'analysis': start('vibrator_analysis', 'analysis'),
    }
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not {'recorder', 'rerun_bridge', 'analysis'} <= set(
            n.split(':')[0] for n in diag):
        ex.spin_once(timeout_sec=0.05)
    procs['sweep_generator'] = start('vibrator_sim', 'sweep_generator', 'exit_when_done:=true',
                                     'autostart_wait_for:=simulator,recorder,rerun_bridge,'
                                     'analysis')
    cpu0 = {k: psutil.Process(p.pid).cpu_times() for k, p in procs.items()}
    t0 = time.monotonic()
    while procs['sweep_generator'].poll() is None and time.monotonic() - t0 < 120:
        ex.spin_once(timeout_sec=0.05)
    wall = time.monotonic() - t0
    cpu = {}
    for k, p in procs.items():
        if p.poll() is None:
            c = psutil.Process(p.pid).cpu_times()
            cpu[k] = (c.user + c.system - cpu0[k].user - cpu0[k].system) / wall
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    for p in procs.values():
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs.values():
        p.wait(15)
    ex.shutdown()
    node.destroy_node()
    ctx.try_shutdown()
    rec = diag.get('recorder: recording', {})
    missing = sum(int(v) for k, v in rec.items() if k.endswith(' missing'))
    messages = int(rec.get('messages', 0))
    base = cpu.get('simulator', float('nan'))
    lines = [
        SECTION, '',
        f'Measured by `python benchmarks/bench_recording.py` on {platform.node()} '
        f'({os.cpu_count()} cores, Python {platform.python_version()}), '
        f'{time.strftime("%Y-%m-%d")}: one real-time 20 s field-test sweep at the default rates '
        f'({wall:.1f} s of wall time), simulator, sweep generator, recorder and Rerun bridge '
        '(save mode) as installed executables.', '',
        '| quantity | result |', '|---|---|',
        f"| recorder CPU (one core = 100 %) | {100 * cpu.get('recorder', float('nan')):.1f} % "
        f"({cpu.get('recorder', float('nan')) / base:.2f} x the simulator's) |",
        f"| recorder throughput | {messages / wall:.0f} messages/s, {messages} messages |",
        f'| blocks missing (received against published, by sample index) | {missing} |',
        f"| Rerun bridge CPU | {100 * cpu.get('rerun_bridge', float('nan')):.1f} % "
        f"({cpu.get('rerun_bridge', float('nan')) / base:.2f} x the simulator's) |",
        f'| bridge lag behind the simulator, median / max | '
        f'{np.median(lags) if lags else float("nan"):.3f} / '
        f'{max(lags) if lags else float("nan"):.3f} s |',
        f"| live analysis node CPU | {100 * cpu.get('analysis', float('nan')):.1f} % "
        f"({cpu.get('analysis', float('nan')) / base:.2f} x the simulator's) |",
        f"| live analysis: time per state block / lag behind the newest state | "
        f"{diag.get('analysis: live', {}).get('busy_ms_per_block', '?')} ms per 50 ms block / "
        f"{diag.get('analysis: live', {}).get('lag_s', '?')} s |",
        f'| baseline: simulator CPU | {100 * base:.1f} % |', '']
    text = '\n'.join(lines)
    print(text)
    if args.write_docs:
        replace_section(args.write_docs, text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
