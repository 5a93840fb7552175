"""Shared fixtures of the contact tests: small, fast geometries."""
import pytest

from vibrator_sim.contact.fractal_surface import SurfaceParams, grid, heights


@pytest.fixture(scope='module')
def wm_surface():
    """A 64 x 64 W-M sample (D = 2.4, G = 6e-4 mm) and its parameters."""
    p = SurfaceParams(D=2.4, G=6e-7, L=0.1, Ls=0.1 / 12, M=10, seed=3)
    x, y = grid(p, 64)
    return p, heights(p, x, y)
