"""JSON records of the reproduction: conversion of results to strict JSON and back.

NaN and infinities are not JSON; they are written as ``null`` (and read back as ``None``), so
every file is readable by any JSON parser. Numpy scalars and arrays become Python numbers and
lists; dataclasses become dicts.
"""
import dataclasses
import json
import math
import os

import numpy as np

#: Keys every figure record has (checked by the tests and by :func:`check_record`).
RECORD_KEYS = ('figure', 'title', 'preset', 'models', 'study', 'parameters', 'numerics',
               'results', 'claims', 'discussion', 'elapsed_s', 'png')


def jsonable(obj):
    """``obj`` with numpy types, dataclasses, tuples and non-finite floats made strict JSON."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return jsonable(dataclasses.asdict(obj))
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer, int)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def check_record(record):
    """Raise ValueError naming the first missing key of a figure record."""
    missing = [k for k in RECORD_KEYS if k not in record]
    if missing:
        raise ValueError(f'figure record is missing the keys {missing}')
    return record


def record_path(out_dir, figure):
    """``<out_dir>/fig<NN>.json``."""
    return os.path.join(out_dir, f'fig{int(figure):02d}.json')


def write_record(out_dir, record):
    """Write one figure record (strict JSON) and return its path."""
    check_record(record)
    os.makedirs(out_dir, exist_ok=True)
    path = record_path(out_dir, record['figure'])
    with open(path, 'w', encoding='utf-8') as stream:
        json.dump(jsonable(record), stream, indent=1, allow_nan=False)
    return path


def read_records(out_dir):
    """All figure records found in ``out_dir``, keyed by figure number."""
    out = {}
    if not os.path.isdir(out_dir):
        return out
    for name in sorted(os.listdir(out_dir)):
        if name.startswith('fig') and name.endswith('.json'):
            with open(os.path.join(out_dir, name), encoding='utf-8') as stream:
                rec = json.load(stream)
            out[int(rec['figure'])] = rec
    return out
