"""QoS profiles in rosbag2 metadata v9 form, checked against rclpy's enums and rosbags' parser."""
import math

import pytest
import yaml
from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy, qos_profile_sensor_data)

from vibrator_sim.bag.qos import (PROFILE_KEYS, duration_dict, policy_name, qos_from_profile,
                                  qos_profile_dict, qos_profiles_yaml)

INFINITE = {'sec': 9223372036, 'nsec': 854775807}


@pytest.mark.parametrize('kind, enum', [('history', HistoryPolicy),
                                        ('reliability', ReliabilityPolicy),
                                        ('durability', DurabilityPolicy),
                                        ('liveliness', LivelinessPolicy)])
def test_policy_numbers_agree_with_rclpy(kind, enum):
    for member in enum:
        assert policy_name(kind, member) == member.name.lower()
        assert policy_name(kind, int(member)) == member.name.lower()
        assert policy_name(kind, member.name) == member.name.lower()
        assert policy_name(kind, f'RMW_QOS_POLICY_{kind.upper()}_{member.name}') \
            == member.name.lower()


def test_bad_policy_values_name_the_policy():
    with pytest.raises(ValueError, match='reliability = 9'):
        policy_name('reliability', 9)
    with pytest.raises(ValueError, match="durability = 'sticky'"):
        policy_name('durability', 'sticky')
    with pytest.raises(ValueError, match='kind'):
        policy_name('colour', 1)


def test_durations():
    assert duration_dict('deadline', 0) == {'sec': 0, 'nsec': 0}
    assert duration_dict('deadline', 2**63 - 1) == INFINITE
    assert duration_dict('deadline', math.inf) == INFINITE
    assert duration_dict('lifespan', Duration(seconds=1, nanoseconds=500_000_000)) == {
        'sec': 1, 'nsec': 500_000_000}
    assert duration_dict('lifespan', {'sec': 3, 'nsec': 4}) == {'sec': 3, 'nsec': 4}
    for bad in [-1, math.nan, 1.5, 2**63, {'sec': 1, 'nsec': 10**9}, {'sec': -1, 'nsec': 0},
                'x']:
        with pytest.raises(ValueError, match='lifespan'):
            duration_dict('lifespan', bad)


def test_from_rclpy_profile():
    profile = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=7,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(seconds=2), lifespan=Duration(nanoseconds=5),
                         liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                         liveliness_lease_duration=Duration(seconds=1, nanoseconds=1))
    assert qos_from_profile(profile) == {
        'history': 'keep_all', 'depth': 7, 'reliability': 'best_effort',
        'durability': 'transient_local', 'deadline': {'sec': 2, 'nsec': 0},
        'lifespan': {'sec': 0, 'nsec': 5}, 'liveliness': 'manual_by_topic',
        'liveliness_lease_duration': {'sec': 1, 'nsec': 1},
        'avoid_ros_namespace_conventions': False}
    assert list(qos_from_profile(qos_profile_sensor_data)) == list(PROFILE_KEYS)


def test_profile_validation():
    good = qos_from_profile(QoSProfile(depth=10))
    with pytest.raises(ValueError, match='depth = -1'):
        qos_profile_dict({**good, 'depth': -1})
    with pytest.raises(ValueError, match='unknown keys'):
        qos_profile_dict({**good, 'colour': 1})
    missing = dict(good)
    del missing['lifespan']
    with pytest.raises(ValueError, match='lifespan'):
        qos_profile_dict(missing)
    with pytest.raises(ValueError, match='avoid_ros_namespace_conventions'):
        qos_profile_dict({**good, 'avoid_ros_namespace_conventions': 'no'})


def test_channel_yaml_is_read_back_by_rosbags():
    metadata = pytest.importorskip('rosbags.rosbag2.metadata')
    enums = pytest.importorskip('rosbags.interfaces')
    profiles = [qos_from_profile(QoSProfile(depth=10)),
                {**qos_from_profile(qos_profile_sensor_data), 'deadline': 2**63 - 1}]
    text = qos_profiles_yaml(profiles)
    assert yaml.safe_load(text) == [qos_profile_dict(p) for p in profiles]
    parsed = metadata.parse_qos(text)
    assert [q.reliability for q in parsed] == [enums.QosReliability.RELIABLE,
                                               enums.QosReliability.BEST_EFFORT]
    assert [q.depth for q in parsed] == [10, 5]
    assert parsed[1].deadline.sec == INFINITE['sec']
    assert parsed[1].deadline.nsec == INFINITE['nsec']
    assert qos_profiles_yaml([]) == ''
