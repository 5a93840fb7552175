"""A look as a person would: the ``.rrd`` in the web viewer, headless Chromium (WebGL).

Skips when Chromium, node or playwright-core is missing (see docs/recording.md to install).
"""
import importlib.util
from pathlib import Path

import pytest

import recording_helpers as h  # noqa: F401  (sets up the ROS environment for the bag)

from test_rerun_layout import sample_bag  # noqa: E402
from vibrator_analysis.commands import mcap_to_rrd  # noqa: E402

TOOL = Path(__file__).resolve().parents[2] / 'tools' / 'screenshot_rrd.py'


def load_tool():
    spec = importlib.util.spec_from_file_location('screenshot_rrd', TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_web_viewer_draws_the_plots(tmp_path):
    tool = load_tool()
    missing = tool.missing_tools()
    if missing:
        pytest.skip('; '.join(missing))
    sample_bag(tmp_path / 'bag', with_clock=True)
    mcap_to_rrd.convert(tmp_path / 'bag', tmp_path / 'run.rrd')
    png = tmp_path / 'run.png'
    report, checks = tool.screenshot(tmp_path / 'run.rrd', png, wait_s=8.0,
                                     rerun=str(h.rerun_executable()),
                                     env=h.rerun_environment(tmp_path))
    assert report.get('ok'), report
    assert not report.get('crashed') and not report.get('page_errors'), report
    failed = {name: detail for name, (passed, detail) in checks.items() if not passed}
    assert not failed, failed
