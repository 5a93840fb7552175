"""Read parameter defaults from the installed ``config/*.yaml`` files.

The params files are the one source of truth for values. A node started without
``--params-file`` still gets the same defaults, because it reads them from the copy installed
in ``share/vibrator_sim/config`` (found through the ament index, or next to the source tree
when running from a checkout).
"""
import os

import yaml


def config_dir():
    """Return the directory holding the installed params files."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = os.path.join(get_package_share_directory('vibrator_sim'), 'config')
        if os.path.isdir(path):
            return path
    except (ImportError, LookupError, OSError):  # OSError: AMENT_PREFIX_PATH unset
        pass
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, '..', '..', 'config'))


def config_path(file_name):
    return os.path.join(config_dir(), file_name)


def flatten(tree, prefix=''):
    """Flatten nested YAML dictionaries into ROS dotted parameter names."""
    out = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(flatten(value, name + '.'))
        else:
            out[name] = value
    return out


def load_defaults(node_name, file_names, directory=None):
    """Merge the parameters for ``node_name`` from ``file_names``, in order.

    In each file, the ``/**`` section applies first and the node's own section wins, as in
    a ROS params file.

    Returns
    -------
    dict
        Dotted parameter name -> value.
    """
    directory = directory or config_dir()
    merged = {}
    for file_name in file_names:
        with open(os.path.join(directory, file_name), encoding='utf-8') as f:
            doc = yaml.safe_load(f) or {}
        for section in ('/**', node_name, '/' + node_name):
            params = (doc.get(section) or {}).get('ros__parameters') or {}
            merged.update(flatten(params))
    return merged
