"""Shared fixtures of the dynamics tests: the field-test file is the one source of numbers."""
import os

import pytest

from vibrator_sim.dynamics import params as P

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', 'config', 'field_test.yaml')


@pytest.fixture(scope='session')
def field_values():
    return P.load_field_test(CONFIG)


@pytest.fixture(scope='session')
def field_params(field_values):
    return P.dimensional_from_field_test(field_values)


@pytest.fixture(scope='session')
def field_nd(field_values):
    return P.nondimensional_from_values(field_values)


@pytest.fixture(scope='session')
def loss_case(field_nd):
    """A forced case with repeated loss of contact (light damping, rough ground, n = 2.333)."""
    return field_nd.replace(Y=0.5, xi1=0.01, xi2=0.05, n=2.333), 0.9
