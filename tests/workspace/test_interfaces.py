"""Every field of every .msg/.srv states its SI unit or says it is nondimensional."""
import glob
import os
import re

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FILES = sorted(glob.glob(os.path.join(ROOT, 'src', 'vibrator_msgs', 'msg', '*.msg'))
               + glob.glob(os.path.join(ROOT, 'src', 'vibrator_msgs', 'srv', '*.srv')))
FIELD = re.compile(r'^\s*([\w/]+(?:\[\d*\])?)\s+(\w+)(\s*=\s*[^#]+)?\s*(#.*)?$')
UNIT = re.compile(r'\[[^\]]+\]|\bnondimensional\b')


def fields(path):
    """(line number, type, name, comment) of every field and constant in a .msg/.srv."""
    out = []
    with open(path, encoding='utf-8') as f:
        for number, line in enumerate(f, 1):
            stripped = line.strip()
            if not stripped or stripped.startswith('#') or stripped == '---':
                continue
            m = FIELD.match(line.rstrip('\n'))
            assert m, f'{path}:{number}: cannot parse {line!r}'
            out.append((number, m.group(1), m.group(2), m.group(4) or ''))
    return out


def test_there_are_interface_files():
    names = {os.path.basename(p) for p in FILES}
    for expected in ('ContactModel.msg', 'VibratorState.msg', 'DriveBlock.msg', 'JumpEvent.msg',
                     'PoincareSection.msg', 'FrequencyResponse.msg',
                     'RecomputeContactModel.srv', 'StartSweep.srv', 'StopSweep.srv'):
        assert expected in names


@pytest.mark.parametrize('path', FILES, ids=os.path.basename)
def test_every_field_states_its_unit(path):
    for number, ftype, name, comment in fields(path):
        assert UNIT.search(comment), \
            f'{os.path.basename(path)}:{number}: field {name!r} has no [unit] or "nondimensional"'


@pytest.mark.parametrize('path', [p for p in FILES if p.endswith('.msg')], ids=os.path.basename)
def test_generated_python_type_matches_the_file(path):
    """The installed type is built from this file (guards a stale install tree)."""
    import importlib
    module = importlib.import_module('vibrator_msgs.msg')
    cls = getattr(module, os.path.basename(path)[:-4])
    declared = {name for _, _, name, _ in fields(path) if not name.isupper()}
    assert set(cls.get_fields_and_field_types()) == declared


def test_high_rate_messages_are_blocks():
    """State, drive and accelerometer data travel as arrays with a rate and a first index."""
    from vibrator_msgs.msg import AccelerometerBlock, DriveBlock, VibratorState
    for cls in (VibratorState, DriveBlock, AccelerometerBlock):
        types = cls.get_fields_and_field_types()
        assert types['sample_rate'] == 'double'
        assert types['first_sample_index'] == 'uint64'
        assert any(t.startswith('sequence<double') for t in types.values())
