"""The Monte-Carlo sweep: same draws for every law, a CSV table and histogram plots."""
import csv

import pytest

from auv_afhsmc.cli import main


def test_sweep_flags_write_a_table_and_plots(tmp_path):
    """The shorthand flags on a 2-worker local cluster: the same draws for each law."""
    out = tmp_path / 'sweep'
    assert main(['sweep', '--runs', '2', '--laws', 'afhsmc,pid', '--duration', '15',
                 '--workers', '2', '--scheduler', 'local', '--csv', '--no-progress',
                 '--out', str(out)]) == 0
    rows = list(csv.DictReader(open(out / 'results.csv')))
    assert len(rows) == 4 and {r['law'] for r in rows} == {'afhsmc', 'pid'}
    by_run = {}
    for r in rows:
        by_run.setdefault(r['run'], set()).add(r['mass'])
    assert all(len(masses) == 1 for masses in by_run.values())    # same draw for each law
    assert all(18.5 * 0.8 <= float(r['mass']) <= 18.5 * 1.2 for r in rows)
    for name in ('settle', 'overshoot', 'final'):
        assert (out / f'sweep_{name}.png').stat().st_size > 1000


def test_a_family_sweep_draws_envelope_vehicles_and_counts_the_criteria(tmp_path):
    out = tmp_path / 'fam'
    assert main(['sweep', '--family', '--runs', '2', '--laws', 'afhsmc', '--duration', '20',
                 '--current-max', '0', '--scheduler', 'none', '--csv', '--no-progress',
                 '--out', str(out)]) == 0
    rows = list(csv.DictReader(open(out / 'results.csv')))
    assert len(rows) == 2 and all(r['criteria_ok'] in ('true', 'false') for r in rows)
    assert len({r['mass'] for r in rows}) == 2 and {r['vehicle'] for r in rows} == {'envelope'}


@pytest.mark.parametrize('argv, why', [
    (['sim', '--duration', '-5'], 'must be > 0'),
    (['sim', '--duration', '0'], 'must be > 0'),
    (['sim', '--duration', 'nan'], 'not a finite number'),
    (['bringup', '--duration', '-3'], 'must be > 0'),
    (['sweep', '--runs', '0'], 'integer >= 1'),
    (['play', 'x.mcap', '--rate', '-1'], 'must be > 0'),
])
def test_absurd_command_line_numbers_are_refused_with_the_reason(argv, why, capsys):
    """Before, `sim --duration -5` ran, printed '-16x real time' and exited 0, and
    `--duration nan` ended on Python's 'cannot convert float NaN to integer'."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert why in err and 'Traceback' not in err, err
