"""TDOF vibrator dynamics core (pure numpy/scipy/numba; never imports rclpy).

Modules, one job each:

* :mod:`.params` -- dimensional and nondimensional parameter sets, conversions, field-test file;
* :mod:`.restoring` -- exact, Taylor and linear ground restoring forces with derivatives;
* :mod:`.equations` -- right-hand sides, energies, forces, the linear frequency response;
* :mod:`.reference` -- scipy ``solve_ivp`` reference with contact events;
* :mod:`.kernels` -- compiled fixed-step kernels (RK4, order-8 tableau, crossing location);
* :mod:`.stepper` -- :class:`~.stepper.RealTimeStepper`, the simulator node's block stepper;
* :mod:`.batch` -- vectorised studies over parameter and initial-condition arrays.

See ``docs/model.md`` for the equations and the measured accuracy.
"""
