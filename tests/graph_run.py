"""Run the simulator and the sweep generator as installed executables, recording their topics.

The recording node subscribes before the drive starts: in sim_time mode the simulator only
advances as the drive arrives, so nothing is published before everyone listens.
"""
import contextlib
from dataclasses import dataclass, field
import os

import numpy as np

from ros_harness import NodeProcess, next_domain_id, spin_until

STATE_FIELDS = ('z1', 'z1_dot', 'z1_ddot', 'z2', 'z2_dot', 'z2_ddot', 'contact_force',
                'ground_force', 'weighted_sum_force', 'drive_force')


@dataclass
class Recording:
    state: list = field(default_factory=list)
    accel: dict = field(default_factory=lambda: {'reaction_mass': [], 'baseplate': []})
    drive: list = field(default_factory=list)
    events: list = field(default_factory=list)
    diagnostics: list = field(default_factory=list)
    response: list = field(default_factory=list)
    jumps: list = field(default_factory=list)
    sections: list = field(default_factory=list)
    qc: list = field(default_factory=list)

    def state_array(self, name):
        return np.concatenate([np.asarray(getattr(m, name)) for m in self.state])

    def state_index(self):
        """Internal (10 kHz) sample index of every state sample."""
        return np.concatenate([(m.first_sample_index + np.arange(len(m.z1))) *
                               int(round(10000.0 / m.sample_rate)) for m in self.state])

    def accel_array(self, frame, name='acceleration'):
        return np.concatenate([np.asarray(getattr(m, name)) for m in self.accel[frame]])

    def last_diagnostics(self):
        return {kv.key: kv.value for kv in self.diagnostics[-1].status[0].values}


def record(node):
    """Subscribe ``node`` to the simulator's and generator's outputs; return the Recording."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from vibrator_msgs.msg import AccelerometerBlock, DriveBlock, VibratorEvent, VibratorState
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                     reliability=ReliabilityPolicy.RELIABLE)
    rec = Recording()
    node.create_subscription(VibratorState, 'vibrator_state', rec.state.append, qos)
    for frame in rec.accel:
        node.create_subscription(AccelerometerBlock, f'accelerometer/{frame}',
                                 rec.accel[frame].append, qos)
    node.create_subscription(DriveBlock, 'drive', rec.drive.append, qos)
    node.create_subscription(VibratorEvent, 'vibrator_events', rec.events.append, qos)
    node.create_subscription(DiagnosticArray, '/diagnostics', rec.diagnostics.append, qos)
    from vibrator_msgs.msg import FrequencyResponse, JumpEvent, PoincareSection, SweepQC
    node.create_subscription(FrequencyResponse, 'frequency_response', rec.response.append, qos)
    node.create_subscription(JumpEvent, 'jump_events', rec.jumps.append, qos)
    node.create_subscription(PoincareSection, 'poincare_section', rec.sections.append, qos)
    node.create_subscription(SweepQC, 'sweep_qc', rec.qc.append, qos)
    return rec


def wait_for_publishers(executor, node, topics, timeout=20.0):
    spin_until(executor, lambda: all(node.count_publishers(t) > 0 for t in topics), timeout,
               f'publishers of {topics}')


def run_sim_time_sweep(node_process, make_node, executor, *, sim_args=(), gen_args=(),
                       end_index=None, timeout=120.0, analysis_args=None, done=None):
    """Run one sweep in sim_time and return the Recording once ``end_index`` is published."""
    probe = make_node('recording_probe')
    rec = record(probe)
    sim = node_process('vibrator_sim', 'simulator',
                       ['--ros-args', '-p', 'clock_mode:=sim_time', *sim_args])
    topics = ['vibrator_state', 'accelerometer/baseplate', 'accelerometer/reaction_mass',
              'vibrator_events']
    extra = []
    if analysis_args is not None:
        extra.append(node_process('vibrator_analysis', 'analysis',
                                  ['--ros-args', '-p', 'use_sim_time:=true', *analysis_args]))
        topics += ['frequency_response', 'sweep_qc']
    wait_for_publishers(executor, probe, topics)
    if analysis_args is not None:
        spin_until(executor, lambda: 'analysis' in {
            i.node_name for i in probe.get_subscriptions_info_by_topic('/vibrator_state')},
            20.0, 'the analysis node to subscribe')
    # The generator starts once both the simulator and this probe listen to the drive.
    listeners = 'simulator,recording_probe' + (',analysis' if analysis_args is not None else '')
    gen = node_process('vibrator_sim', 'sweep_generator',
                       ['--ros-args', '-p', 'use_sim_time:=true',
                        '-p', f'autostart_wait_for:={listeners}', *gen_args])

    def finished():
        if done is not None:
            return done(rec)
        return rec.state and rec.state_index()[-1] >= end_index
    try:
        spin_until(executor, finished, timeout, 'the end of the run')
        drain(executor, rec)
    except TimeoutError as e:
        logs = '\n'.join(f'--- {p.cmd[0]}\n{p.output[-3000:]}' for p in (sim, gen, *extra))
        raise TimeoutError(f'{e}\n{logs}') from None
    finally:
        executor.remove_node(probe)
        probe.destroy_node()
    for proc in (gen, sim, *extra):
        assert proc.stop() == 0, proc.output
    return rec, sim.output, gen.output


def drain(executor, rec, quiet=0.5, timeout=20.0):
    """Spin until no message arrived for ``quiet`` s: the executor serves topics in no fixed
    order, so one topic's backlog may still be queued when another one's condition is met."""
    import time

    def total():
        return (len(rec.state) + len(rec.drive) + sum(map(len, rec.accel.values()))
                + len(rec.response) + len(rec.qc))
    deadline = time.monotonic() + timeout
    last, last_change = total(), time.monotonic()
    while time.monotonic() - last_change < quiet:
        if time.monotonic() > deadline:
            raise TimeoutError('messages kept coming while draining')
        executor.spin_once(timeout_sec=0.05)
        if total() != last:
            last, last_change = total(), time.monotonic()


@contextlib.contextmanager
def isolated_ros(cwd):
    """Module-scope stand-in for the per-test fixtures: own domain, context, executor, procs."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    domain = next_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    executor = SingleThreadedExecutor(context=context)
    procs = []

    def node_process(pkg, exe, args=()):
        procs.append(NodeProcess(pkg, exe, args, env=env, cwd=cwd))
        return procs[-1]

    def make_node(name):
        node = Node(name, context=context)
        executor.add_node(node)
        return node
    try:
        yield node_process, make_node, executor
    finally:
        for proc in procs:
            proc.kill()
        for node in list(executor.get_nodes()):
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        context.try_shutdown()
