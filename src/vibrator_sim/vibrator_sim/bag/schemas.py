"""Complete ``ros2msg`` message definitions and RIHS01 type hashes from installed interfaces.

A reader that meets a topic it has no compiled type for (Foxglove, rosbags, Rerun) builds a
decoder from the schema stored in the MCAP file. That schema must therefore carry the type's own
``.msg`` text *and* every type it depends on, recursively. This module builds that text exactly
the way rosbag2 (Jazzy) does in ``rosbag2_cpp::LocalMessageDefinitionSource::get_full_text``:

* the root type's ``.msg`` file text comes first, verbatim, without a delimiter;
* each dependency found in a text is appended after ``'\\n'``, a line of 80 ``=`` characters
  and a line ``MSG: <pkg>/<Type>``, followed by that type's verbatim text;
* dependencies of one text are visited in sorted (``std::set``) order, depth first, and each
  type is written once per definition (a global "seen" set);
* a dependency is named as it is written in the field (``std_msgs/Header``); a short name in
  the same package (``DiagnosticStatus``) is qualified with the package (``diagnostic_msgs/
  DiagnosticStatus``).

Field types are found with the same regular expression rosbag2 uses, so comments, constants,
default values, fixed, bounded and unbounded arrays and bounded strings are handled as rosbag2
handles them. One deliberate difference: ``wstring`` is treated as a primitive (rosbag2 would
look for a package named after the enclosing one and fall back to IDL).

The type hash is read from the ``share/<pkg>/msg/<Type>.json`` type-description file that
``rosidl_generator_type_description`` installs next to every ``.msg`` file (ROS 2 Iron and
later). It is the REP 2011 ``RIHS01_<sha256>`` string that rosbag2 stores as
``type_description_hash`` in ``metadata.yaml`` and as the channel metadata ``topic_type_hash``.

Package share directories are located the way the ament resource index defines them: a prefix
``P`` holds package ``pkg`` when ``P/share/ament_index/resource_index/packages/pkg`` exists, and
its share directory is then ``P/share/pkg``. The prefixes are ``AMENT_PREFIX_PATH`` (first
match wins, as in ``ament_index_python``), or ``sys.prefix`` when that variable is unset (a
virtual environment holding the ROS wheels).

References
----------
.. [1] rosbag2, ``docs/message_definition_encoding.md`` and
   ``rosbag2_cpp/src/rosbag2_cpp/message_definitions/local_message_definition_source.cpp``.
.. [2] REP 2011, "Evolving Message Types" (RIHS01 type hashes).
"""
import json
import logging
import os
import re
import sys
from pathlib import Path

logger = logging.getLogger(__name__)

#: The 80-character line that separates definitions in ``ros2msg`` text.
DELIMITER_LINE = '=' * 80

#: Schema encoding name of the MCAP ``ros2msg`` well-known encoding.
SCHEMA_ENCODING = 'ros2msg'

#: Field types that need no definition. rosbag2's list plus ``wstring`` (see module docstring).
PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'})

# The field-type pattern of rosbag2's MSG_FIELD_TYPE_REGEX: a type token at the start of a line
# (after optional whitespace), an optional array suffix, then whitespace. Comment lines start
# with '#' and bounded strings continue with '<', so neither matches.
_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')

_ROS_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_NAME_RE = re.compile(rf'^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$')

#: Longest dependency chain followed before giving up (rosbag2 uses 50).
MAX_RECURSION_DEPTH = 50

_RIHS01_RE = re.compile(r'^RIHS01_[0-9a-f]{64}$')


def split_type_name(type_name):
    """Split a ROS interface type name into package, namespace and type.

    Parameters
    ----------
    type_name : str
        ``'pkg/msg/Type'`` or the short form ``'pkg/Type'`` (namespace ``msg``).

    Returns
    -------
    tuple of str
        ``(package, namespace, type)``.

    Raises
    ------
    ValueError
        If ``type_name`` is not of either form.

    Examples
    --------
    >>> split_type_name('sensor_msgs/msg/Imu')
    ('sensor_msgs', 'msg', 'Imu')
    >>> split_type_name('std_msgs/Header')
    ('std_msgs', 'msg', 'Header')
    """
    if not isinstance(type_name, str):
        raise TypeError(f'type_name = {type_name!r} must be a str like "sensor_msgs/msg/Imu"')
    match = _TYPE_NAME_RE.match(type_name)
    if match is None:
        raise ValueError(
            f'type_name = {type_name!r} is not a ROS interface type name: must be '
            '"pkg/msg/Type" or "pkg/Type"')
    package, namespace, name = match.groups()
    return package, namespace or 'msg', name


def canonical_type_name(type_name):
    """Return the full ``pkg/msg/Type`` form of ``type_name`` (the MCAP schema name)."""
    package, namespace, name = split_type_name(type_name)
    return f'{package}/{namespace}/{name}'


def ament_prefixes(environ=None):
    """Return the install prefixes searched for interface files.

    Parameters
    ----------
    environ : mapping, optional
        Environment to read ``AMENT_PREFIX_PATH`` from; defaults to ``os.environ``.

    Returns
    -------
    list of pathlib.Path
        The ``AMENT_PREFIX_PATH`` entries in order, or ``[sys.prefix]`` if it is unset or empty.
    """
    environ = os.environ if environ is None else environ
    value = environ.get('AMENT_PREFIX_PATH', '')
    prefixes = [Path(p) for p in value.split(os.pathsep) if p]
    return prefixes or [Path(sys.prefix)]


def package_share_directory(package, prefixes=None):
    """Locate a package's share directory through the ament resource index.

    Parameters
    ----------
    package : str
        Package name, e.g. ``'std_msgs'``.
    prefixes : sequence of path-like, optional
        Install prefixes to search in order; defaults to :func:`ament_prefixes`.

    Returns
    -------
    pathlib.Path
        ``<prefix>/share/<package>`` of the first prefix that registers ``package``.

    Raises
    ------
    LookupError
        If no prefix registers the package.
    """
    prefixes = ament_prefixes() if prefixes is None else [Path(p) for p in prefixes]
    for prefix in prefixes:
        marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
        if marker.is_file():
            return prefix / 'share' / package
    raise LookupError(
        f'package = {package!r} is not in the ament index of any prefix '
        f'{[str(p) for p in prefixes]}: is AMENT_PREFIX_PATH set and the package installed?')


def interface_file(type_name, suffix, prefixes=None):
    """Return the path of an installed interface file ``share/<pkg>/<ns>/<Type><suffix>``.

    Raises
    ------
    LookupError
        If the package or the file is not installed.
    """
    package, namespace, name = split_type_name(type_name)
    path = package_share_directory(package, prefixes) / namespace / f'{name}{suffix}'
    if not path.is_file():
        raise LookupError(f'type_name = {type_name!r}: no interface file {path}')
    return path


def msg_dependencies(text, package):
    """Return the non-primitive field types a ``.msg`` text refers to, as rosbag2 finds them.

    Parameters
    ----------
    text : str
        Verbatim ``.msg`` file text.
    package : str
        Package the text belongs to; qualifies short (same-package) type names.

    Returns
    -------
    list of str
        Sorted, unique ``pkg/Type`` names (the order of rosbag2's ``std::set``).

    Examples
    --------
    >>> msg_dependencies('std_msgs/Header header\\nKeyValue[] values\\nbyte OK=0\\n',
    ...                  'diagnostic_msgs')
    ['diagnostic_msgs/KeyValue', 'std_msgs/Header']
    """
    found = set()
    for match in _FIELD_TYPE_RE.finditer(text):
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        found.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(found)


def read_msg_text(type_name, prefixes=None):
    """Return the verbatim text of an installed ``.msg`` file (UTF-8)."""
    return interface_file(type_name, '.msg', prefixes).read_text(encoding='utf-8')


def message_definition(type_name, prefixes=None):
    """Build the complete ``ros2msg`` definition of a message type, as rosbag2 writes it.

    Parameters
    ----------
    type_name : str
        ``'pkg/msg/Type'`` or ``'pkg/Type'``.
    prefixes : sequence of path-like, optional
        Install prefixes to search; defaults to :func:`ament_prefixes`.

    Returns
    -------
    str
        The root type's ``.msg`` text followed by every dependency, each preceded by
        ``'\\n' + 80*'=' + '\\nMSG: pkg/Type\\n'`` (see the module docstring for the order).

    Raises
    ------
    LookupError
        If the type or one of its dependencies is not installed.
    RecursionError
        If the dependency chain is deeper than :data:`MAX_RECURSION_DEPTH`.
    """
    seen = set()
    cache = {}

    def load(name):
        if name not in cache:
            package = split_type_name(name)[0]
            text = read_msg_text(name, prefixes)
            cache[name] = (text, msg_dependencies(text, package))
        return cache[name]

    def append(name, depth):
        if depth <= 0:
            raise RecursionError(
                f'type_name = {type_name!r}: dependency chain deeper than {MAX_RECURSION_DEPTH}')
        text, dependencies = load(name)
        parts = [text]
        for dependency in dependencies:
            if dependency in seen:
                continue
            seen.add(dependency)
            parts.append(f'\n{DELIMITER_LINE}\nMSG: {dependency}\n')
            parts.append(append(dependency, depth - 1))
        return ''.join(parts)

    return append(type_name, MAX_RECURSION_DEPTH)


def split_definition(definition):
    """Split a ``ros2msg`` definition into ``[(name, text), ...]`` (the root's name is None).

    This is the inverse of the concatenation in :func:`message_definition`; useful to check
    that every dependency is present.
    """
    pieces = definition.split(f'\n{DELIMITER_LINE}\n')
    result = [(None, pieces[0])]
    for piece in pieces[1:]:
        header, _, text = piece.partition('\n')
        if not header.startswith('MSG: '):
            raise ValueError(f'definition piece {header!r} does not start with "MSG: "')
        result.append((header[len('MSG: '):], text))
    return result


def type_description_hash(type_name, prefixes=None):
    """Read the RIHS01 type hash of a type from its installed ``.json`` type description.

    Parameters
    ----------
    type_name : str
        ``'pkg/msg/Type'`` or ``'pkg/Type'``.
    prefixes : sequence of path-like, optional
        Install prefixes to search; defaults to :func:`ament_prefixes`.

    Returns
    -------
    str
        ``'RIHS01_'`` followed by 64 lowercase hex digits.

    Raises
    ------
    LookupError
        If the ``.json`` file is missing or holds no hash for the type.
    """
    full_name = canonical_type_name(type_name)
    path = interface_file(full_name, '.json', prefixes)
    with path.open(encoding='utf-8') as stream:
        description = json.load(stream)
    for entry in description.get('type_hashes', []):
        if entry.get('type_name') == full_name:
            value = entry.get('hash_string', '')
            if not _RIHS01_RE.match(value):
                raise LookupError(f'{path}: hash {value!r} of {full_name} is not RIHS01')
            return value
    raise LookupError(f'{path}: no type hash for {full_name}')


def is_type_hash(value):
    """Return True if ``value`` is a well-formed ``RIHS01_<64 hex>`` string."""
    return isinstance(value, str) and bool(_RIHS01_RE.match(value))
