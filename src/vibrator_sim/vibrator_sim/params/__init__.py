"""Parameter schemas and defaults of the ROS nodes, with no ROS import.

The values live only in ``config/*.yaml`` (ROS params-file layout). This package holds what
the YAML cannot: each parameter's type, unit, description and valid range, and the function
that checks a value against them. The ROS glue is :mod:`vibrator_sim.nodes.node_params`.
"""
from vibrator_sim.params.spec import ParamSpec, ParameterRangeError, check_value  # noqa: F401
from vibrator_sim.params.defaults import load_defaults, config_path  # noqa: F401
