"""Rough-ground contact: from a W-M fractal ground to the contact law f = k x^n.

Modules (one job each):

- :mod:`.fractal_surface` -- W-M heights and exact gradients, statistics, D from the spectrum.
- :mod:`.materials` -- pad and ground moduli, Poisson ratios, E'.
- :mod:`.bem` -- FFT boundary elements (half-space, periodic or zero-padded; finite depth).
- :mod:`.layer_kernel` -- compliance of an elastic layer bonded to a rigid base.
- :mod:`.fe` -- scikit-fem hexahedral block, rigid flat pad, active-set contact.
- :mod:`.power_law_fit` -- f = k x^n by linear-space NLLS and log-log OLS, with CIs.
- :mod:`.pad_scaling` -- patch to pad, N/mm^n, zs2, omega_s, a2, a3.
- :mod:`.contact_law` -- :func:`compute_contact_law`, the entry point of the ground node.
- :mod:`.result_cache` -- on-disk cache keyed by a hash of every input.

Nothing here imports rclpy.
"""
