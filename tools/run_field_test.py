"""`make run`: the paper's field-test sweep through the whole graph, logged to MCAP and Rerun.

Starts the graph of ``vibrator_graph.launch.yaml`` (the same file ``ros2 launch`` uses) with
the project's launcher, on simulated time (the simulator publishes /clock and advances in
lock-step with the drive, so the run is deterministic and nothing is late on a busy machine),
waits for the one 20 s sweep to end, and prints a summary read back
from the recorded bag: topics and message counts, the contact model, detected jumps, the
sweep QC, and where the outputs are.
"""
import datetime
import glob
import os
import sys

import yaml

from vibrator_sim import launcher

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONSUMERS = 'simulator,recorder,analysis,rerun_bridge'


def decode(bag_dir, topics):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    out = {t: [] for t in topics}
    for path in sorted(glob.glob(os.path.join(bag_dir, '*.mcap'))):
        with open(path, 'rb') as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, _, msg in reader.iter_decoded_messages(topics=list(topics)):
                out[channel.topic].append(msg)
    return out


def summary(run_dir, rrd_path):
    bags = sorted(d for d in glob.glob(os.path.join(run_dir, '*'))
                  if os.path.isfile(os.path.join(d, 'metadata.yaml')))
    if not bags:
        print(f'no bag was written under {run_dir}', file=sys.stderr)
        return 1
    bag = bags[-1]
    with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as f:
        meta = yaml.safe_load(f)['rosbag2_bagfile_information']
    print(f"\n== topics ({meta['message_count']} messages, "
          f"{meta['duration']['nanoseconds'] * 1e-9:.1f} s)")
    for t in sorted(meta['topics_with_message_count'],
                    key=lambda t: t['topic_metadata']['name']):
        md = t['topic_metadata']
        print(f"  {md['name']:<32} {md['type']:<36} {t['message_count']:>7}")
    msgs = decode(bag, ['/contact_model', '/jump_events', '/sweep_qc'])
    print('\n== contact model')
    for m in msgs['/contact_model'][-1:]:
        print(f'  method {m.method}: k = {m.k:.6g} N/m^n ({m.k * 1e-3 ** m.n:.6g} N/mm^n), '
              f'n = {m.n:.4g}, zs2 = {m.static_settlement * 1e3:.4g} mm, '
              f'Ft = {m.static_load / 1e3:.1f} kN')
    print('\n== jumps')
    if not msgs['/jump_events']:
        print('  none (the field test is heavily damped: u xi1 + xi2 = 1.73)')
    for m in msgs['/jump_events']:
        print(f"  {m.mass}: {'up' if m.jump_direction == 0 else 'down'} at {m.frequency:.3f} Hz "
              f'(Omega {m.omega:.4f})')
    print('\n== sweep QC (weighted-sum ground force against the pilot)')
    for m in msgs['/sweep_qc']:
        print(f'  sweep {m.sweep_id}: fundamental {m.fundamental_force_mean / 1e3:.1f} kN mean, '
              f'phase error {m.phase_error_rms:.1f} deg rms, THD {m.thd_mean:.2f} % mean '
              f'({m.thd_peak:.2f} % peak)')
    print('\n== outputs')
    print(f'  bag (MCAP, rosbag2 layout): {os.path.relpath(bag, ROOT)}')
    print(f'  Rerun recording:            {os.path.relpath(rrd_path, ROOT)}')
    print(f'  open it with:               .venv/bin/rerun {os.path.relpath(rrd_path, ROOT)}')
    print(f'  or in a browser:            .venv/bin/rerun --web-viewer '
          f'{os.path.relpath(rrd_path, ROOT)}')
    return 0


def main():
    stamp = datetime.datetime.now().strftime('%Y%m%d_%H%M%S')
    run_dir = os.path.join(ROOT, 'runs', f'field_test_{stamp}')
    os.makedirs(run_dir, exist_ok=True)
    rrd_path = os.path.join(run_dir, 'field_test.rrd')
    print(f'field-test sweep, outputs in {os.path.relpath(run_dir, ROOT)}/')
    code = launcher.launch(launcher.default_launch_file(), {
        'output_dir': run_dir, 'rrd_path': rrd_path, 'run_once': 'true',
        'wait_for': CONSUMERS, 'clock_mode': 'sim_time', 'use_sim_time': 'true'})
    if code != 0:
        print(f'the graph ended with exit code {code}', file=sys.stderr)
    return summary(run_dir, rrd_path) or code


if __name__ == '__main__':
    sys.exit(main())
