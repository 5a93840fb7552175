"""Complete ros2msg definitions and type hashes, checked against rosbag2 and other parsers."""
import json
import os
import sys
from pathlib import Path

import pytest

from vibrator_sim.bag import schemas
from vibrator_sim.bag.schemas import (DELIMITER_LINE, canonical_type_name, message_definition,
                                      msg_dependencies, package_share_directory,
                                      split_definition, split_type_name,
                                      type_description_hash)

# Types the simulator graph and the recorder use, spanning nested types, fixed and unbounded
# arrays, string arrays, constants and same-package short names.
TYPES = ['std_msgs/msg/String', 'sensor_msgs/msg/Imu', 'diagnostic_msgs/msg/DiagnosticArray',
         'std_msgs/msg/Float64MultiArray', 'sensor_msgs/msg/JointState',
         'rosgraph_msgs/msg/Clock', 'builtin_interfaces/msg/Time']


def make_prefix(root, packages):
    """Create an install prefix with an ament index: {pkg: {Type: msg_text}}."""
    index = root / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    for package, types in packages.items():
        (index / package).write_text('')
        msg_dir = root / 'share' / package / 'msg'
        msg_dir.mkdir(parents=True)
        for name, text in types.items():
            (msg_dir / f'{name}.msg').write_text(text)
    return root


def test_split_type_name_forms_and_errors():
    assert split_type_name('sensor_msgs/msg/Imu') == ('sensor_msgs', 'msg', 'Imu')
    assert split_type_name('std_msgs/Header') == ('std_msgs', 'msg', 'Header')
    assert canonical_type_name('std_msgs/Header') == 'std_msgs/msg/Header'
    for bad in ['Imu', 'sensor_msgs/msg/Imu/x', '/a/b', 'pkg/1Type', '']:
        with pytest.raises(ValueError, match='type_name'):
            split_type_name(bad)


def test_share_directory_matches_ament_index_python(monkeypatch):
    ament_index_python = pytest.importorskip('ament_index_python')
    monkeypatch.setenv('AMENT_PREFIX_PATH', sys.prefix)
    for package in ['std_msgs', 'sensor_msgs', 'diagnostic_msgs', 'builtin_interfaces']:
        expected = Path(ament_index_python.get_package_share_directory(package))
        assert package_share_directory(package) == expected


def test_missing_package_and_type_raise_lookup_error(tmp_path):
    prefix = make_prefix(tmp_path / 'p', {'a_msgs': {'A': 'b_msgs/B b\n'}})
    with pytest.raises(LookupError, match='no_such_pkg'):
        package_share_directory('no_such_pkg', [prefix])
    with pytest.raises(LookupError, match='Missing'):
        message_definition('a_msgs/msg/Missing', [prefix])
    with pytest.raises(LookupError, match='b_msgs'):  # a dependency that is not installed
        message_definition('a_msgs/msg/A', [prefix])


def test_rosbag2_reference_example(tmp_path):
    # The expected text of rosbag2_cpp's test_local_message_definition_source (can_find_msg_deps).
    prefix = make_prefix(tmp_path / 'p', {'rosbag2_test_msgdefs': {
        'ComplexMsg': 'rosbag2_test_msgdefs/BasicMsg b\n', 'BasicMsg': 'float32 c\n'}})
    assert message_definition('rosbag2_test_msgdefs/ComplexMsg', [prefix]) == (
        'rosbag2_test_msgdefs/BasicMsg b\n'
        '\n'
        '================================================================================\n'
        'MSG: rosbag2_test_msgdefs/BasicMsg\n'
        'float32 c\n')


def test_order_dedup_and_syntax_forms(tmp_path):
    # Sorted dependencies per text, depth first, each type once; comments, constants, defaults,
    # bounded strings and all array forms are not mistaken for (or hide) a type.
    prefix = make_prefix(tmp_path / 'p', {
        'a_msgs': {
            'Root': ('# Zeta would be a type if comments were parsed\n'
                     'int32 LIMIT=3\n'
                     'string<=10 label "x"\n'
                     'Zeta z\n'
                     '  b_msgs/Beta[<=3] betas  # bounded array of another package\n'
                     'a_msgs/Alpha[] alphas\n'
                     'float64[9] covariance\n'
                     'Zeta[2] two_zetas\n'),
            'Alpha': 'b_msgs/Beta beta\nuint8 n 7\n',
            'Zeta': 'wstring w\n',
        },
        'b_msgs': {'Beta': 'bool ok\n'},
    })
    assert msg_dependencies((prefix / 'share/a_msgs/msg/Root.msg').read_text(), 'a_msgs') == [
        'a_msgs/Alpha', 'a_msgs/Zeta', 'b_msgs/Beta']
    text = message_definition('a_msgs/msg/Root', [prefix])
    names = [name for name, _ in split_definition(text)]
    # Root; Alpha, then Alpha's Beta (depth first); Zeta; Beta is not repeated.
    assert names == [None, 'a_msgs/Alpha', 'b_msgs/Beta', 'a_msgs/Zeta']
    root = (prefix / 'share/a_msgs/msg/Root.msg').read_text()
    alpha = (prefix / 'share/a_msgs/msg/Alpha.msg').read_text()
    assert text.startswith(root + '\n' + DELIMITER_LINE + '\nMSG: a_msgs/Alpha\n' + alpha)
    assert text.count(DELIMITER_LINE) == 3
    assert len(DELIMITER_LINE) == 80 and set(DELIMITER_LINE) == {'='}


def closure_with_rosidl_parser(type_name):
    """Dependency closure found by the ROS .msg parser (rosidl_adapter), an independent parser."""
    parser = pytest.importorskip('rosidl_adapter.parser')
    todo = [type_name]
    seen = set()
    while todo:
        package, _, name = schemas.split_type_name(todo.pop())
        path = schemas.interface_file(f'{package}/msg/{name}', '.msg')
        spec = parser.parse_message_file(package, str(path))
        for field in spec.fields:
            if field.type.is_primitive_type():
                continue
            dep = f'{field.type.pkg_name}/{field.type.type}'
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


@pytest.mark.parametrize('type_name', TYPES)
def test_installed_definitions_are_complete(type_name):
    text = message_definition(type_name)
    pieces = split_definition(text)
    assert pieces[0] == (None, schemas.read_msg_text(type_name))
    names = [name for name, _ in pieces[1:]]
    assert len(names) == len(set(names))
    assert set(names) == closure_with_rosidl_parser(type_name)
    for name, body in pieces[1:]:
        assert body == schemas.read_msg_text(name)


@pytest.mark.parametrize('type_name', TYPES)
def test_rosbags_rebuilds_the_type_with_the_installed_hash(type_name):
    # rosbags parses the embedded text with its own grammar and computes the RIHS01 hash of
    # the result; it equals the hash rosidl generated at build time only if every dependency
    # is present and correctly parsed.
    typesys = pytest.importorskip('rosbags.typesys')
    store = typesys.get_typestore(typesys.Stores.EMPTY)
    store.register(typesys.get_types_from_msg(message_definition(type_name), type_name))
    assert store.hash_rihs01(type_name) == type_description_hash(type_name)


@pytest.mark.parametrize('type_name', TYPES)
def test_type_hash_recomputed_by_rosidl(type_name):
    gen = pytest.importorskip('rosidl_generator_type_description')
    path = schemas.interface_file(type_name, '.json')
    description = json.loads(path.read_text())
    value = type_description_hash(type_name)
    assert schemas.is_type_hash(value)
    assert value == gen.calculate_type_hash(description['type_description_msg'])


def test_default_prefixes_follow_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv('AMENT_PREFIX_PATH', os.pathsep.join([str(tmp_path / 'a'), sys.prefix]))
    assert schemas.ament_prefixes() == [tmp_path / 'a', Path(sys.prefix)]
    monkeypatch.delenv('AMENT_PREFIX_PATH')
    assert schemas.ament_prefixes() == [Path(sys.prefix)]
