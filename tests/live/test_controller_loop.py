"""A controller in the loop through ROS: the reference phase-lock drives the simulator from
its accelerometers, and the phase error of the weighted-sum ground force converges."""
import numpy as np
import pytest

from graph_run import isolated_ros, record, wait_for_publishers
from ros_harness import spin_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_phase_error_converges(tmp_path_factory):
    from std_msgs.msg import Float64
    errors = []
    with isolated_ros(tmp_path_factory.mktemp('loop')) as (node_process, make_node, executor):
        probe = make_node('loop_probe')
        rec = record(probe)
        probe.create_subscription(Float64, 'controller/phase_error',
                                  lambda m: errors.append(m.data), 100)
        sim = node_process('vibrator_sim', 'simulator',
                           ['--ros-args', '-p', 'clock_mode:=sim_time'])
        wait_for_publishers(executor, probe, ['vibrator_state', 'accelerometer/baseplate'])
        ctl = node_process('vibrator_analysis', 'controller_example',
                           ['--ros-args', '-p', 'wait_for:=simulator,loop_probe'])
        blocks = int(6.0 * 2000) // 100        # the pilot of config/controller_example.yaml
        spin_until(executor, lambda: len(errors) >= blocks - 5, 120.0,
                   'phase errors of the control blocks')
        assert ctl.stop() == 0 and sim.stop() == 0
    e = np.abs(np.asarray(errors))
    assert np.all(np.isfinite(e))
    settled = e[len(e) // 3:]
    # the loop locks: late errors are small, and smaller than at the start
    assert np.sqrt(np.mean(settled ** 2)) < 5.0, settled
    assert np.max(e[: len(e) // 6]) > 2 * np.sqrt(np.mean(settled ** 2))
    # what the simulator applied is the controller's drive: a weighted-sum ground force exists
    assert np.max(np.abs(rec.state_array('weighted_sum_force'))) > 1e4
