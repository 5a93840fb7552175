"""The quick reproduction run: complete strict-JSON records, PNGs, both models, the docs page."""
import argparse
import json
import os

import numpy as np
import pytest

from vibrator_analysis.reproduction import records, report, runner

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def _strict_load(path):
    def reject(token):
        raise ValueError(f'{path}: non-strict JSON constant {token}')
    with open(path, encoding='utf-8') as stream:
        return json.load(stream, parse_constant=reject)


def test_every_figure_has_a_complete_strict_json_record(quick_run):
    out, _ = quick_run
    for fig in runner.ALL_FIGURES:
        rec = _strict_load(records.record_path(out, fig))
        records.check_record(rec)
        assert rec['figure'] == fig
        assert rec['preset'] == 'quick'
        assert set(rec['results']) == {'exact', 'taylor'}
        assert rec['claims'], f'fig {fig} has no claim rows'
        for row in rec['claims']:
            assert set(row) >= {'claim', 'exact', 'taylor', 'verdict', 'evidence'}
            assert row['exact'] and row['taylor'] and row['verdict']


def test_every_figure_wrote_a_png(quick_run):
    out, recs = quick_run
    for fig, rec in recs.items():
        assert rec['png'] == os.path.basename(rec['png']), 'records name the PNG beside them'
        png = os.path.join(out, rec['png'])
        with open(png, 'rb') as stream:
            head = stream.read(8)
        assert head == PNG_MAGIC, f'fig {fig}: {png} is not a PNG'
        assert os.path.getsize(png) > 10_000


def test_check_record_names_the_missing_key():
    with pytest.raises(ValueError, match='claims'):
        records.check_record({k: None for k in records.RECORD_KEYS if k != 'claims'})


def test_invalid_figure_number_is_rejected():
    with pytest.raises(ValueError, match='8..18'):
        runner.check_figures([7])


def test_docs_page_is_rendered_from_the_records(quick_run, tmp_path):
    out, recs = quick_run
    md = tmp_path / 'reproduction.md'
    text = report.render(records.read_records(out), out_dir=out, md_path=str(md))
    for fig in runner.ALL_FIGURES:
        assert f'## Fig. {fig}:' in text
    assert text.count('| paper claim | ours (exact) | ours (Taylor) | numerics | verdict |') \
        == len(runner.ALL_FIGURES)
    # The page quotes each record's own result strings, so a record change shows up in it.
    row = recs[18]['claims'][0]
    assert row['exact'] in text and row['taylor'] in text
    changed = records.read_records(out)
    changed[18]['claims'][0]['exact'] = 'period 7 (altered record)'
    assert 'period 7 (altered record)' in report.render(changed, out_dir=out)


def test_command_writes_docs_and_refuses_no_action(quick_run, tmp_path, field_config):
    from vibrator_analysis.commands import reproduce

    out, _ = quick_run
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    md = tmp_path / 'docs' / 'reproduction.md'
    assert reproduce.run(parser.parse_args(['--out', out, '--write-docs', str(md)])) == 0
    assert md.read_text().startswith('# Reproduction')
    assert reproduce.run(parser.parse_args(['--out', out])) == 2


def test_thin_record_sizes_stay_small(quick_run):
    out, _ = quick_run
    for fig in runner.ALL_FIGURES:
        assert os.path.getsize(records.record_path(out, fig)) < 5_000_000


def test_jsonable_maps_non_finite_to_null():
    v = records.jsonable({'a': np.array([1.0, np.nan, np.inf]), 'b': np.int64(3),
                          'c': (np.float32(0.5), np.bool_(True))})
    assert v == {'a': [1.0, None, None], 'b': 3, 'c': [0.5, True]}


def test_claims_rederived_from_the_json_equal_those_of_the_run(quick_run):
    """The JSON keeps everything the verdicts need: re-deriving from disk changes nothing."""
    out, recs = quick_run
    on_disk = records.read_records(out)
    for fig, rec in recs.items():
        again = runner.rederive(on_disk[fig])
        assert again['claims'] == records.jsonable(rec['claims']), fig
