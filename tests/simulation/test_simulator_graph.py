"""The simulator driven by the sweep generator through ROS, in sim_time: determinism, physics."""
import numpy as np
import pytest

from graph_run import isolated_ros, run_sim_time_sweep
from vibrator_sim.dynamics import stepper as rt
from vibrator_sim.dynamics.params import dimensional_from_field_test
from vibrator_sim.nodes.conversions import from_time
from vibrator_sim.params import load_defaults
from vibrator_sim.params.schemas import NODES
from vibrator_sim.realtime.engine import engine_from_parameters

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RATE = 10000.0
FIELD_TEST_END = int(22.0 * RATE) - 500   # 20 s sweep + 2 s listen, minus one state block


def simulator_defaults():
    return load_defaults('simulator', NODES['simulator'][1])


def offline_engine():
    p = simulator_defaults()
    plant = dimensional_from_field_test({k[6:]: v for k, v in p.items()
                                         if k.startswith('plant.')})
    return engine_from_parameters(p, plant, buffer_s=60.0)


@pytest.fixture(scope='module')
def _two_runs(tmp_path_factory):
    """Two sim_time runs of the whole field-test sweep, shared by this module's tests."""
    with isolated_ros(tmp_path_factory.mktemp('graph')) as (node_process, make_node, executor):
        return [run_sim_time_sweep(node_process, make_node, executor,
                                   end_index=FIELD_TEST_END)[0] for _ in range(2)]


def test_field_test_sweep_is_bit_identical_across_runs_and_to_offline(_two_runs):
    a, b = _two_runs
    n = min(len(a.state_index()), len(b.state_index()))
    assert n * 5 >= FIELD_TEST_END
    for name in ('z1', 'z2', 'z1_ddot', 'z2_ddot', 'contact_force', 'weighted_sum_force'):
        assert np.array_equal(a.state_array(name)[:n], b.state_array(name)[:n]), name
    for frame in ('reaction_mass', 'baseplate'):
        m = min(len(a.accel_array(frame)), len(b.accel_array(frame)))
        assert np.array_equal(a.accel_array(frame)[:m], b.accel_array(frame)[:m]), frame

    # The same drive through the core, offline, gives the same numbers.
    starts = np.array([blk.first_sample_index for blk in a.drive])
    lengths = np.array([len(blk.force) for blk in a.drive])
    assert np.array_equal(starts[1:], starts[:-1] + lengths[:-1]), 'the probe lost drive blocks'
    engine = offline_engine()
    for blk in a.drive:
        assert engine.submit(from_time(blk.first_sample_time), blk.sample_rate,
                             np.asarray(blk.force), sweep_id=blk.sweep_id).accepted
    idx = a.state_index()[:n]
    out = engine.step(int(idx[-1]))
    rows = out.rows[out.state_rows]
    scale = np.max(np.abs(rows), axis=0)
    for name, col in (('z1', rt.COL_Z1), ('z2', rt.COL_Z2), ('z2_ddot', rt.COL_Z2_DDOT),
                      ('weighted_sum_force', rt.COL_WEIGHTED_SUM)):
        got = a.state_array(name)[:n]
        np.testing.assert_allclose(got, rows[:n, col], rtol=0, atol=1e-9 * scale[col],
                                   err_msg=name)
    m = len(a.accel_array('baseplate'))
    np.testing.assert_allclose(a.accel_array('baseplate'), out.accel[1].measured[:m],
                               rtol=1e-9, atol=1e-12)


def amplitude_by_frequency(rec, values, bins):
    """Half peak-to-peak of ``values`` (at the state samples) per 1 Hz bin of drive frequency."""
    idx = rec.state_index()
    freq = np.concatenate([np.asarray(b.frequency) for b in rec.drive])
    drive_index = np.concatenate([int(round(from_time(b.first_sample_time) * RATE))
                                  + np.arange(len(b.force)) for b in rec.drive])
    f = np.interp(idx, drive_index, freq)
    return np.array([0.5 * np.ptp(values[(f >= lo) & (f < lo + 1)]) for lo in bins])


def linear_amplitude(plant, f_hz, force):
    from vibrator_sim.dynamics.equations import linear_frequency_response
    from vibrator_sim.dynamics.params import to_nondimensional
    nd = to_nondimensional(plant)
    X = linear_frequency_response(2 * np.pi * f_hz / nd.omega_s, u=nd.u, n=nd.n, xi1=nd.xi1,
                                  xi2=nd.xi2, r=nd.r, Y=force / plant.Ft)
    return np.abs(X[:, 1]) * plant.zs2


def test_field_test_response_follows_the_linearised_frequency_response(_two_runs):
    """The field test is so damped (u xi1 + xi2 = 1.73) that z2 peaks at Omega ~ 0.36, not 1.

    Through ROS, the baseplate displacement amplitude against the drive's instantaneous
    frequency matches the analytic response of the linearised Eq. 6 (an independent
    computation) within 3 % over 10-100 Hz, and peaks in the same 1 Hz bin.
    """
    rec = _two_runs[0]
    plant = offline_engine().plant
    bins = np.arange(10.0, 100.0, 1.0)
    measured = amplitude_by_frequency(rec, rec.state_array('z2'), bins)
    linear = linear_amplitude(plant, bins + 0.5, plant.F)
    np.testing.assert_allclose(measured, linear, rtol=0.03)
    assert abs(bins[np.argmax(measured)] - bins[np.argmax(linear)]) <= 1.0


def test_lightly_damped_resonance_is_at_omega_1(tmp_path_factory):
    """With the paper's study damping (xi1 = 0.01, xi2 = 0.05) and a small drive, the published
    baseplate acceleration peaks at Omega = 1, i.e. omega_s / 2 pi = 40.6 Hz."""
    with isolated_ros(tmp_path_factory.mktemp('light')) as (node_process, make_node, executor):
        rec = run_sim_time_sweep(
            node_process, make_node, executor, end_index=int(19.5 * RATE),
            sim_args=['-p', 'plant.xi1:=0.01', '-p', 'plant.xi2:=0.05'],
            gen_args=['-p', 'amplitude.force:=10000.0', '-p', 'listen_time:=0.0'])[0]
    a2 = np.concatenate([np.asarray(m.acceleration_ideal) for m in rec.accel['baseplate']])
    accel_index = np.concatenate([5 * (m.first_sample_index + np.arange(len(m.acceleration)))
                                  for m in rec.accel['baseplate']])
    freq = np.concatenate([np.asarray(b.frequency) for b in rec.drive])
    drive_index = np.concatenate([int(round(from_time(b.first_sample_time) * RATE))
                                  + np.arange(len(b.force)) for b in rec.drive])
    f = np.interp(accel_index, drive_index, freq)
    bins = np.arange(10.0, 100.0, 1.0)
    amp = np.array([0.5 * np.ptp(a2[(f >= lo) & (f < lo + 1)]) for lo in bins])
    peak = bins[np.argmax(amp)] + 0.5
    f_s = offline_engine().plant.omega_s / (2 * np.pi)
    assert abs(peak - f_s) <= 2.0, (peak, f_s)


def test_published_weighted_sum_is_minus_m1_a1_plus_m2_a2(_two_runs):
    rec = _two_runs[0]
    plant = offline_engine().plant
    ws = -(plant.m1 * rec.state_array('z1_ddot') + plant.m2 * rec.state_array('z2_ddot'))
    scale = np.max(np.abs(ws))
    np.testing.assert_allclose(rec.state_array('weighted_sum_force'), ws, rtol=0,
                               atol=1e-9 * scale)
    np.testing.assert_allclose(rec.state_array('ground_force'), ws, rtol=0, atol=1e-9 * scale)


def test_no_drive_problems_in_a_clean_run(_two_runs):
    diag = _two_runs[0].last_diagnostics()
    for key in ('drive_rejected_blocks', 'drive_late_blocks', 'drive_gap_samples',
                'drive_duplicate_samples'):
        assert diag[key] == '0', (key, diag)
