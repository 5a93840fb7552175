"""The short examples in the analysis modules' docstrings are run as tests."""
import doctest
import importlib

import pytest

MODULES = ['forced_rk4', 'periodicity', 'poincare', 'lyapunov', 'zero_one_test', 'spectrum',
           'frequency_response', 'jumps', 'sweep_envelope', 'bifurcation', 'tdof_adapter']


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f'vibrator_analysis.{name}')
    failed, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert failed == 0
