"""A recorded drive, replayed from its bag by the sweep generator on sim time, reproduces the
recorded run bit for bit."""
import numpy as np
import pytest

from graph_run import isolated_ros, run_sim_time_sweep

pytestmark = [pytest.mark.ros, pytest.mark.slow]
RATE = 10000.0


def write_bag(directory, drive_blocks):
    from rclpy.serialization import serialize_message

    from vibrator_sim.bag import BagWriter
    writer = BagWriter(directory)
    writer.add_topic('/drive', 'vibrator_msgs/msg/DriveBlock', qos_profiles=[])
    for msg in drive_blocks:
        stamp = msg.first_sample_time
        writer.write('/drive', serialize_message(msg), stamp.sec * 10**9 + stamp.nanosec)
    writer.close()


def test_replayed_bag_reproduces_the_recorded_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('replay')
    sweep = ['-p', 'sweep.length:=3.0', '-p', 'listen_time:=0.5']
    end = int(3.4 * RATE)
    with isolated_ros(tmp) as (node_process, make_node, executor):
        original = run_sim_time_sweep(node_process, make_node, executor, end_index=end,
                                      gen_args=sweep)[0]
        write_bag(str(tmp / 'drive_bag'), original.drive)
        replayed = run_sim_time_sweep(
            node_process, make_node, executor, end_index=end,
            gen_args=['-p', f'replay.file:={tmp}/drive_bag', '-p', 'listen_time:=0.0'])[0]
    n = min(len(original.state_index()), len(replayed.state_index()))
    assert n * 5 >= end
    assert np.array_equal(original.state_index()[:n], replayed.state_index()[:n])
    for name in ('drive_force', 'z1', 'z2', 'z2_ddot', 'weighted_sum_force'):
        assert np.array_equal(original.state_array(name)[:n], replayed.state_array(name)[:n]), \
            name
    m = min(len(original.accel_array('baseplate')), len(replayed.accel_array('baseplate')))
    assert np.array_equal(original.accel_array('baseplate')[:m],
                          replayed.accel_array('baseplate')[:m])
