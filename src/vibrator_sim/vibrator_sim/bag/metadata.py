"""The rosbag2 bag metadata (``metadata.yaml``, version 9) as plain data.

rosbag2 describes a bag directory with ``metadata.yaml``::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: ...}
      starting_time: {nanoseconds_since_epoch: ...}
      message_count: ...
      topics_with_message_count:
        - topic_metadata:
            name: /topic
            type: pkg/msg/Type
            serialization_format: cdr
            offered_qos_profiles: [ ...v9 profiles... ]
            type_description_hash: RIHS01_...
          message_count: ...
      compression_format: ''
      compression_mode: ''
      relative_file_paths: [<name>_0.mcap]
      files:
        - path: <name>_0.mcap
          starting_time: {nanoseconds_since_epoch: ...}
          duration: {nanoseconds: ...}
          message_count: ...
      custom_data: ~
      ros_distro: jazzy

The keys are in the order of rosbag2's ``YAML::convert<BagMetadata>::encode``. The MCAP storage
plugin writes the *inner* map (without ``rosbag2_bagfile_information``) as the
``serialized_metadata`` entry of an MCAP metadata record named ``rosbag2``; a reader that finds
that record takes the metadata version (and so the QoS format) from it.

``compression_format``/``compression_mode`` describe rosbag2's *file* or *message* compression.
MCAP chunk compression is a storage detail, so rosbag2 leaves both empty for it; so do we.

References
----------
.. [1] rosbag2, ``rosbag2_storage/include/rosbag2_storage/yaml.hpp`` and
   ``rosbag2_storage_mcap/src/mcap_storage.cpp`` (``update_metadata``).
"""
import yaml

from .qos import qos_profiles_list

#: The metadata version this module writes (rosbag2 Jazzy).
METADATA_VERSION = 9
#: ``ros_distro`` written to the metadata.
ROS_DISTRO = 'jazzy'
#: Top-level key of ``metadata.yaml``.
TOP_KEY = 'rosbag2_bagfile_information'
#: Name of the MCAP metadata record that carries ``serialized_metadata``.
MCAP_METADATA_NAME = 'rosbag2'


def topic_information(*, name, type_name, qos_profiles, type_hash, message_count,
                      serialization_format='cdr'):
    """Return one ``topics_with_message_count`` entry.

    Parameters
    ----------
    name : str
        Topic name.
    type_name : str
        ``pkg/msg/Type``.
    qos_profiles : list of dict
        Offered QoS profiles (see :func:`vibrator_sim.bag.qos.qos_profile_dict`).
    type_hash : str
        ``RIHS01_...`` or ``''`` when unknown.
    message_count : int
        Messages recorded on the topic.
    serialization_format : str, default 'cdr'
    """
    return {
        'topic_metadata': {
            'name': name,
            'type': type_name,
            'serialization_format': serialization_format,
            'offered_qos_profiles': qos_profiles_list(qos_profiles),
            'type_description_hash': type_hash or '',
        },
        'message_count': int(message_count),
    }


def bag_metadata(*, file_name, topics, starting_time_ns, duration_ns, custom_data=None,
                 storage_identifier='mcap'):
    """Return the inner metadata map (the value under ``rosbag2_bagfile_information``).

    Parameters
    ----------
    file_name : str
        The storage file's name relative to the bag directory, e.g. ``'run_0.mcap'``.
    topics : list of dict
        Entries from :func:`topic_information`.
    starting_time_ns : int
        Earliest message log time, ns since the epoch (0 for an empty bag).
    duration_ns : int
        Latest minus earliest log time, ns (>= 0).
    custom_data : dict of str to str, optional
        Free key/value strings (rosbag2's ``custom_data``).
    storage_identifier : str, default 'mcap'

    Returns
    -------
    dict
    """
    if duration_ns < 0:
        raise ValueError(f'duration_ns = {duration_ns} is out of range: must be >= 0')
    custom_data = dict(custom_data or {})
    for key, value in custom_data.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise ValueError(f'custom_data[{key!r}] = {value!r}: keys and values must be str')
    message_count = sum(int(t['message_count']) for t in topics)
    return {
        'version': METADATA_VERSION,
        'storage_identifier': storage_identifier,
        'duration': {'nanoseconds': int(duration_ns)},
        'starting_time': {'nanoseconds_since_epoch': int(starting_time_ns)},
        'message_count': message_count,
        'topics_with_message_count': list(topics),
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{
            'path': file_name,
            'starting_time': {'nanoseconds_since_epoch': int(starting_time_ns)},
            'duration': {'nanoseconds': int(duration_ns)},
            'message_count': message_count,
        }],
        # rosbag2 (yaml-cpp) writes an empty map as null: `custom_data: ~`.
        'custom_data': custom_data or None,
        'ros_distro': ROS_DISTRO,
    }


def dump_yaml(data):
    """Dump metadata to block-style YAML with the keys in insertion order."""
    return yaml.safe_dump(data, default_flow_style=False, sort_keys=False)


def metadata_file_text(metadata):
    """Return the text of ``metadata.yaml`` for an inner metadata map."""
    return dump_yaml({TOP_KEY: metadata})


def serialized_metadata(metadata):
    """Return the ``serialized_metadata`` string of the ``rosbag2`` MCAP metadata record."""
    return dump_yaml(metadata)
