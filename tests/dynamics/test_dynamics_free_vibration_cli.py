"""The free-vibration command writes its JSON and PNG from the field-test file."""
import argparse
import json
import os

from vibrator_analysis.commands import free_vibration as cmd
from vibrator_sim.dynamics import restoring as R

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', 'config', 'field_test.yaml')


def test_command_writes_json_and_png(tmp_path, field_values):
    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    args = parser.parse_args(['--n', '2.333', '--model', 'exact', '--points', '4',
                              '--periods', '120', '--out', str(tmp_path), '--config', CONFIG])
    assert cmd.run(args) == 0
    data = json.loads((tmp_path / 'free_vibration.json').read_text())
    assert (tmp_path / 'free_vibration.png').stat().st_size > 10000
    assert data['u'] == field_values['u'] and data['r'] == field_values['r']
    (case,) = data['cases']
    # Weak coupling: the TDOF threshold is within 2e-3 below the SDOF closed form.
    assert 0.0 <= R.contact_loss_threshold_sdof(2.333) - case['A_max'] <= 2e-3
    # 120 x 2 pi is ~5 periods of the slow mode: enough to resolve w1 to ~0.1 %.
    assert case['w2_max_reduction_pct'] > 5.0 and case['w1_max_change_pct'] < 0.5
