"""QoS profiles in the form rosbag2 (Jazzy, metadata version 9) stores them.

rosbag2 records, per topic, the QoS profiles that the topic's publishers *offered*, so that a
player can offer the same again. Since metadata version 9 (rosbag2 PR #1476, Jazzy) a profile
is a YAML map with the policies as lowercase string names:

.. code-block:: yaml

    - history: keep_last
      depth: 10
      reliability: reliable
      durability: volatile
      deadline:
        sec: 9223372036
        nsec: 854775807
      lifespan: {sec: ..., nsec: ...}
      liveliness: automatic
      liveliness_lease_duration: {sec: ..., nsec: ...}
      avoid_ros_namespace_conventions: false

In ``metadata.yaml`` (and the ``serialized_metadata`` of the ``rosbag2`` MCAP metadata record)
``offered_qos_profiles`` holds that list as YAML; in the MCAP channel metadata it holds the
same list dumped to a YAML *string* (``rosbag2_storage::serialize_rclcpp_qos_vector``).

The enum numbers are those of ``rmw/types.h`` (and of ``rclpy.qos``'s IntEnums); the names
are those of ``rmw_qos_*_policy_to_str``, with ``unknown`` for the UNKNOWN value as rosbag2
writes it. Durations are ``rmw_time_t`` split into whole seconds and nanoseconds; the DDS
"infinite" value 2**63 - 1 ns becomes ``{sec: 9223372036, nsec: 854775807}``, exactly what
rosbag2 records for Fast DDS publishers.

This module does not import rclpy: :func:`qos_from_profile` reads any object with the
attributes of ``rclpy.qos.QoSProfile``.

References
----------
.. [1] rosbag2, ``rosbag2_storage/src/rosbag2_storage/qos.cpp``.
.. [2] rmw, ``rmw/include/rmw/types.h`` and ``rmw/src/qos_string_conversions.c``.
"""
import math

import yaml

#: rmw_qos_history_policy_t values -> rosbag2 v9 names.
HISTORY = {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'}
#: rmw_qos_reliability_policy_t values -> names.
RELIABILITY = {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown',
               4: 'best_available'}
#: rmw_qos_durability_policy_t values -> names.
DURABILITY = {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
              4: 'best_available'}
#: rmw_qos_liveliness_policy_t values -> names (2, MANUAL_BY_NODE, was removed from rmw).
LIVELINESS = {0: 'system_default', 1: 'automatic', 3: 'manual_by_topic', 4: 'unknown',
              5: 'best_available'}

_POLICIES = {'history': HISTORY, 'reliability': RELIABILITY, 'durability': DURABILITY,
             'liveliness': LIVELINESS}
_DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')

#: Keys of a profile, in the order rosbag2 writes them.
PROFILE_KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
                'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions')

#: RMW_DURATION_INFINITE in nanoseconds (INT64_MAX).
DURATION_INFINITE_NS = 2**63 - 1
NS_PER_S = 1_000_000_000


def policy_name(kind, value):
    """Return the rosbag2 v9 string of one QoS policy value.

    Parameters
    ----------
    kind : {'history', 'reliability', 'durability', 'liveliness'}
        The policy.
    value : int or str
        The rmw enum number (an ``rclpy.qos`` IntEnum member works), or a name in any case,
        with or without the ``RMW_QOS_POLICY_<KIND>_`` prefix.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If the value is not one of the policy's values.

    Examples
    --------
    >>> policy_name('reliability', 2)
    'best_effort'
    >>> policy_name('history', 'KEEP_LAST')
    'keep_last'
    """
    if kind not in _POLICIES:
        raise ValueError(f'kind = {kind!r} is not a QoS policy: must be one of {list(_POLICIES)}')
    table = _POLICIES[kind]
    if isinstance(value, bool):
        raise ValueError(f'{kind} = {value!r} is not a {kind} policy value')
    if isinstance(value, int):
        if value not in table:
            raise ValueError(
                f'{kind} = {value} is out of range: must be one of {sorted(table)}')
        return table[int(value)]
    if isinstance(value, str):
        name = value.lower()
        prefix = f'rmw_qos_policy_{kind}_'
        if name.startswith(prefix):
            name = name[len(prefix):]
        if name not in table.values():
            raise ValueError(
                f'{kind} = {value!r} is not a {kind} policy: must be one of '
                f'{list(table.values())}')
        return name
    raise ValueError(f'{kind} = {value!r} must be an int or a str')


def duration_dict(name, value):
    """Return ``{'sec': s, 'nsec': ns}`` (``rmw_time_t``) for a duration.

    Parameters
    ----------
    name : str
        Policy name, used in error messages.
    value : int or float or dict or object with ``nanoseconds``
        Nanoseconds (an integral float is accepted), a ``{'sec', 'nsec'}`` map, or an
        ``rclpy.duration.Duration``-like object. ``math.inf`` means infinite.

    Returns
    -------
    dict
        ``sec`` in [0, 9223372036], ``nsec`` in [0, 999999999].

    Raises
    ------
    ValueError
        On negative, NaN or non-integral values.
    """
    if hasattr(value, 'nanoseconds') and not isinstance(value, (int, float, dict)):
        value = value.nanoseconds
    if isinstance(value, dict):
        try:
            sec, nsec = value['sec'], value['nsec']
        except KeyError:
            raise ValueError(f'{name} = {value!r} must have keys "sec" and "nsec"') from None
        for part, v in (('sec', sec), ('nsec', nsec)):
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f'{name}.{part} = {v!r} is out of range: must be an int >= 0')
        if nsec >= NS_PER_S:
            raise ValueError(f'{name}.nsec = {nsec} is out of range: must be < {NS_PER_S}')
        return {'sec': sec, 'nsec': nsec}
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{name} = {value!r} must be nanoseconds (int), a sec/nsec map or a '
                         'Duration')
    if isinstance(value, float):
        if value == math.inf:
            value = DURATION_INFINITE_NS
        elif not math.isfinite(value) or value != int(value):
            raise ValueError(f'{name} = {value!r} ns is out of range: must be a whole, finite '
                             'number of nanoseconds or inf')
        value = int(value)
    if not 0 <= value <= DURATION_INFINITE_NS:
        raise ValueError(f'{name} = {value} ns is out of range: must be in [0, 2**63 - 1]')
    sec, nsec = divmod(value, NS_PER_S)
    return {'sec': sec, 'nsec': nsec}


def qos_profile_dict(profile):
    """Normalise one QoS profile to the rosbag2 metadata version 9 form.

    Parameters
    ----------
    profile : mapping
        Keys :data:`PROFILE_KEYS` (``avoid_ros_namespace_conventions`` may be omitted and
        defaults to False). Policies as accepted by :func:`policy_name`, ``depth`` an int >= 0,
        durations as accepted by :func:`duration_dict`.

    Returns
    -------
    dict
        Keys in :data:`PROFILE_KEYS` order, string policies, ``{'sec', 'nsec'}`` durations.

    Raises
    ------
    ValueError
        On a missing or unknown key, or a bad value.
    """
    if not hasattr(profile, 'keys'):
        raise ValueError(f'profile = {profile!r} must be a mapping with keys {PROFILE_KEYS}')
    unknown = set(profile.keys()) - set(PROFILE_KEYS)
    if unknown:
        raise ValueError(f'profile has unknown keys {sorted(unknown)}: valid keys are '
                         f'{PROFILE_KEYS}')
    missing = [k for k in PROFILE_KEYS[:-1] if k not in profile]
    if missing:
        raise ValueError(f'profile is missing keys {missing}')
    depth = profile['depth']
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise ValueError(f'depth = {depth!r} is out of range: must be an int >= 0')
    avoid = profile.get('avoid_ros_namespace_conventions', False)
    if not isinstance(avoid, bool):
        raise ValueError(f'avoid_ros_namespace_conventions = {avoid!r} must be a bool')
    out = {}
    for key in PROFILE_KEYS:
        if key in _POLICIES:
            out[key] = policy_name(key, profile[key])
        elif key in _DURATIONS:
            out[key] = duration_dict(key, profile[key])
        elif key == 'depth':
            out[key] = int(depth)
        else:
            out[key] = avoid
    return out


def qos_profiles_list(profiles):
    """Normalise a sequence of profiles with :func:`qos_profile_dict` (may be empty)."""
    if isinstance(profiles, (str, bytes)) or not hasattr(profiles, '__iter__'):
        raise ValueError(f'qos_profiles = {profiles!r} must be a list of profile mappings')
    return [qos_profile_dict(p) for p in profiles]


def qos_profiles_yaml(profiles):
    """Dump normalised profiles to the YAML string of the MCAP channel metadata.

    Parameters
    ----------
    profiles : list of dict
        Profiles as accepted by :func:`qos_profile_dict`.

    Returns
    -------
    str
        A block-style YAML sequence (``''`` for no profiles, as rosbag2 readers accept).
    """
    normalised = qos_profiles_list(profiles)
    if not normalised:
        return ''
    return yaml.safe_dump(normalised, default_flow_style=False, sort_keys=False)


def qos_from_profile(profile):
    """Convert an ``rclpy.qos.QoSProfile``-like object to a plain profile dict.

    The object needs the attributes ``history``, ``depth``, ``reliability``, ``durability``,
    ``deadline``, ``lifespan``, ``liveliness``, ``liveliness_lease_duration`` (Durations with
    ``.nanoseconds``) and ``avoid_ros_namespace_conventions``; this is what
    ``Node.get_publishers_info_by_topic(...)[i].qos_profile`` returns.

    Returns
    -------
    dict
        Normalised as by :func:`qos_profile_dict`.
    """
    try:
        raw = {key: getattr(profile, key) for key in PROFILE_KEYS}
    except AttributeError as exc:
        raise ValueError(f'profile = {profile!r} lacks a QoSProfile attribute: {exc}') from None
    return qos_profile_dict(raw)
