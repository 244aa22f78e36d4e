"""Studies: the study file, its seeded runs, the engines' equal tables, Parquet parts, resume."""
import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest
import yaml

from auv_afhsmc.cli import main
from auv_afhsmc.study import driver, engine, spec, table

SMALL = {'name': 'small', 'design': 'factorial', 'duration': 12.0, 'seed': 5,
         'laws': ['afhsmc', 'pid'], 'vehicles': ['paper', {'family': 2, 'seed': 3}],
         'setpoints': ['case1', {'random': 30}],
         'currents': [0.0, {'speed': 0.1, 'directions': 2}]}


def write_study(path, **over):
    path.write_text(yaml.safe_dump({'study': dict(SMALL, **over)}))
    return str(path)


STUDIES = os.path.join(os.path.dirname(__file__), '..', 'config', 'studies')


@pytest.mark.parametrize('name', sorted(n for n in os.listdir(STUDIES) if n.endswith('.yaml')))
def test_every_shipped_study_file_loads_and_draws_its_first_run(name):
    s = spec.load(os.path.join(STUDIES, name))
    assert s.n_runs > 0 and s.run(0)['run'] == 0


def test_the_acceptance_study_is_fifty_vehicles_on_case_1_and_ten_set_points():
    """Issue 14's acceptance: every vehicle of a family of 50, on case 1 and 10 random
    set-points, each its own draw."""
    s = spec.load(os.path.join(STUDIES, 'acceptance.yaml'))
    runs = s.all_runs()
    assert s.n_runs == 550 and len({r['inputs']['vehicle'] for r in runs}) == 50
    first = [r for r in runs if r['inputs']['vehicle'] == runs[0]['inputs']['vehicle']]
    assert [r['case1'] for r in first] == [True] + [False] * 10
    assert len({r['inputs']['setpoint_x'] for r in first}) == 11


def test_a_factorial_design_has_every_combination_and_seeded_draws():
    s = spec.Study(SMALL)
    assert s.n_runs == 3 * 2 * 3 * 1               # vehicles x set-points x currents x waves
    runs = s.all_runs()
    assert [r['run'] for r in runs] == list(range(s.n_runs))
    assert runs == spec.Study(SMALL).all_runs()    # the same study draws the same runs
    combos = {(r['inputs']['vehicle'], r['case1'], r['inputs']['current_speed'],
               round(r['inputs']['current_direction'], 6)) for r in runs}
    assert len(combos) == s.n_runs
    fam = [r for r in runs if r['inputs']['vehicle'] == 'family3:1']
    assert len(fam) == 6 and fam[0]['overrides']['plant']['vehicle.m'] == \
        fam[0]['overrides']['controller']['model.m']            # the model is exact
    rnd = [r for r in runs if not r['case1']]
    assert len({r['inputs']['setpoint_x'] for r in rnd}) == len(rnd)   # drawn per run
    assert all(1.0 <= -r['inputs']['setpoint_z'] <= 10.0 for r in rnd)
    # every run seeds the plant's random processes differently
    assert len({r['overrides']['plant']['seed'] for r in runs}) == s.n_runs
    assert spec.Study(dict(SMALL, seed=6)).run(1) != s.run(1)


@pytest.mark.parametrize('name', ['example', 'family200'])
def test_the_shipped_study_files_load(name):
    path = os.path.join(os.path.dirname(__file__), '..', 'config', 'studies', f'{name}.yaml')
    s = spec.load(path)
    assert s.n_runs == {'example': 70, 'family200': 200}[name]
    assert s.run(s.n_runs - 1)['duration'] == 180.0


def test_a_study_sets_node_parameters_for_every_run():
    s = spec.Study(dict(SMALL, params={'controller': {'guidance.line_cur_share': 0.08},
                                       'plant': {'physics_dt': 0.005}}))
    for r in s.all_runs():
        assert r['overrides']['controller']['guidance.line_cur_share'] == 0.08
        assert r['overrides']['plant']['physics_dt'] == 0.005
    fam = [r for r in s.all_runs() if r['inputs']['vehicle'].startswith('family')]
    assert all('model.m' in r['overrides']['controller'] for r in fam)   # kept beside them


def test_the_shorthand_draws_what_the_flags_say():
    s = spec.shorthand(30, ['afhsmc'], seed=3, spread=0.2, current_max=0.2)
    runs = s.all_runs()
    assert all(18.5 * 0.8 <= r['overrides']['plant']['vehicle.m'] <= 18.5 * 1.2 for r in runs)
    assert all(0 <= r['inputs']['current_speed'] <= 0.2 for r in runs)
    assert all(abs(r['inputs']['setpoint_x'] - 11.0) <= 2.0 for r in runs)
    assert len({r['overrides']['plant']['vehicle.m'] for r in runs}) == 30
    fam = spec.shorthand(4, ['afhsmc'], seed=4, current_max=0.0, family_draws=True)
    a = fam.run(0)
    assert a['overrides']['plant']['vehicle.m'] == a['overrides']['controller']['model.m']
    assert a != fam.run(1) and a['inputs']['current_speed'] == 0.0


@pytest.mark.parametrize('over, why', [
    ({'design': 'latin'}, 'design: one of factorial, random'),
    ({'laws': ['afhsmc', 'lqr']}, "laws: unknown ['lqr']"),
    ({'vehicles': ['nautilus']}, "vehicles[0]: no shipped vehicle 'nautilus'"),
    ({'setpoints': [[1, 2, 3]]}, 'setpoints[0]: a set-point is [x, y, z, psi]'),
    ({'currents': [-0.1]}, 'currents[0]: expected a finite number >= 0.0'),
    ({'duration': 'long'}, 'duration: expected a finite number'),
    ({'runs': 0}, 'runs: expected an integer >= 1'),
    ({'vehicle': ['paper']}, "unknown study keys ['vehicle']"),
    ({'params': {'controller': {'guidance.nope': 1}}}, "unknown parameter 'guidance.nope'"),
    ({'params': {'estimator': {}}}, 'params.estimator: expected plant, controller'),
])
def test_a_bad_study_is_refused_naming_the_key(over, why):
    with pytest.raises(spec.StudyError) as exc:
        spec.Study(dict(SMALL, **over))
    assert why in str(exc.value)


def _profiling(dask_worker):
    """Whether a Dask worker's statistical profiler runs (for ``Client.run``)."""
    return dask_worker.periodic_callbacks['profile'].is_running()


def test_in_process_a_two_worker_local_cluster_and_a_cluster_address_give_one_table(
        tmp_path):
    from dask.distributed import Client, LocalCluster
    s = spec.Study(dict(SMALL, vehicles=['paper', 'remus100'], currents=[0.0]))
    a = driver.run_study(s, str(tmp_path / 'a'), 'none', progress=False, outputs=False)
    b = driver.run_study(s, str(tmp_path / 'b'), 'local', 2, progress=False, outputs=False)
    assert b.tasks >= 2 and a.table.num_rows == s.n_runs * 2
    assert a.table.equals(b.table)                   # bit for bit, every column
    # a user's cluster, by its scheduler's address
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        c = driver.run_study(s, str(tmp_path / 'c'), cluster.scheduler_address,
                             progress=False, outputs=False)
        # its workers' profiler is stopped for a study and runs again after it
        with Client(cluster.scheduler_address) as probe:
            def profiling():
                return set(probe.run(_profiling).values())
            assert profiling() == {True}
            with engine._client(cluster.scheduler_address, 1):
                assert profiling() == {False}
            assert profiling() == {True}
    assert c.table.equals(a.table)
    rows = a.table.to_pylist()
    assert {r['law'] for r in rows} == {'afhsmc', 'pid'}
    assert {r['vehicle'] for r in rows} == {'paper', 'remus100'}
    assert all(r['final_max_z'] is not None and r['rest_rms_max'] >= 0.0 for r in rows)
    pairs = {}
    for r in rows:                                   # each run by both laws, differently
        pairs.setdefault(r['run'], {})[r['law']] = r['chattering']
    assert all(len(p) == 2 and p['afhsmc'] != p['pid'] for p in pairs.values())


def _environ(name):
    """A variable of a Dask worker's environment (for ``Client.run``)."""
    return os.environ.get(name)


def test_local_workers_keep_glibc_s_own_memory_thresholds(monkeypatch):
    # Dask's nanny sets MALLOC_TRIM_THRESHOLD_, which made every run map and fault in its
    # recording again (engine.LOCAL_CONFIG); its other settings stay. A nanny of Dask's
    # defaults leaves the variable in the environment of the process that started it (as a
    # test above does), and a variable in the environment is passed on, as Dask passes it
    monkeypatch.delenv('MALLOC_TRIM_THRESHOLD_', raising=False)
    with engine._client('local', 1) as client:
        assert set(client.run(_environ, 'MALLOC_TRIM_THRESHOLD_').values()) == {None}
        assert set(client.run(_environ, 'OMP_NUM_THREADS').values()) == {'1'}


def _parts(out):
    d = os.path.join(out, 'parts')
    return [n for n in os.listdir(d) if n.endswith('.parquet')] if os.path.isdir(d) else []


def test_a_killed_study_resumes_to_the_same_table(tmp_path):
    study = write_study(tmp_path / 'study.yaml', currents=[0.0, {'speed': 0.1,
                                                                 'directions': 4}])
    out = str(tmp_path / 'out')
    argv = [sys.executable, '-m', 'auv_afhsmc.cli', 'sweep', study, '--scheduler', 'none',
            '--batch', '1', '--no-progress', '--out', out]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 120
        while len(_parts(out)) < 4 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, 'the study ended before it could be killed'
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    done = len(_parts(out))
    n = spec.load(study).n_runs
    assert 4 <= done < n
    res = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    assert 'were done already (resumed)' in res.stdout, res.stdout
    resumed = pq.read_table(os.path.join(out, 'results.parquet'))
    whole = driver.run_study(spec.load(study), str(tmp_path / 'whole'), 'none', size=1,
                             progress=False, outputs=False)
    assert resumed.equals(whole.table)
    assert whole.runs_run == n


def test_a_torn_part_is_run_again_and_another_study_is_refused(tmp_path):
    s = spec.Study(dict(SMALL, vehicles=['paper'], setpoints=['case1'], currents=[0.0, 0.1]))
    out = str(tmp_path / 'o')
    first = driver.run_study(s, out, 'none', size=1, progress=False, outputs=False)
    with open(table.part_path(out, 1), 'wb') as fh:
        fh.write(b'PAR1 torn')                      # a part cut short by a crash
    again = driver.run_study(s, out, 'none', size=1, progress=False, outputs=False)
    assert again.runs_run == 1 and again.table.equals(first.table)
    other = spec.Study(dict(SMALL, seed=99))
    with pytest.raises(spec.StudyError, match='another study'):
        driver.run_study(other, out, 'none', size=1, progress=False, outputs=False)


def test_sweep_of_a_study_file_writes_parquet_csv_and_plots(tmp_path, capsys):
    study = write_study(tmp_path / 's.yaml', vehicles=['paper'], setpoints=['case1'],
                        currents=[0.0, 0.05], laws=['afhsmc', 'pid'])
    out = tmp_path / 'out'
    assert main(['sweep', study, '--scheduler', 'none', '--csv', '--no-progress',
                 '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'sweep: 4 rows (2 runs x 2 laws)' in text and 'afhsmc:' in text
    t = pq.read_table(out / 'results.parquet')
    assert t.num_rows == 4 and t.column_names == list(table.SCHEMA.names)
    # the columns say what they hold, and the CSV is the same table
    assert b'[s]' in t.schema.field('settle_x').metadata[b'doc']
    c = pacsv.read_csv(out / 'results.csv')
    assert c.column('rest_rms_N').to_pylist() == t.column('rest_rms_N').to_pylist()
    for name in ('settle', 'overshoot', 'final', 'rest', 'criteria'):
        assert (out / f'sweep_{name}.png').stat().st_size > 1000
    meta = json.loads((out / 'study.json').read_text())
    assert meta['runs'] == 2 and meta['laws'] == ['afhsmc', 'pid']


def test_sweep_refuses_a_bad_study_file_and_scheduler(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('study: {vehicles: [nautilus]}\n')
    assert main(['sweep', str(bad), '--scheduler', 'none', '--out', str(tmp_path / 'o')]) == 2
    assert "no shipped vehicle 'nautilus'" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(['sweep', '--scheduler', 'ray://x'])
    assert exc.value.code == 2
    assert 'expected none, local or an address' in capsys.readouterr().err


def test_a_design_constant_of_the_guidance_is_refused_as_a_parameter_saying_so():
    from auv_afhsmc.core.config import run_config
    with pytest.raises(ValueError, match='turn_tol is a design constant of the guidance'):
        run_config('case1', overrides={'controller': {'guidance.turn_tol': 0.05}})
    with pytest.raises(ValueError, match="unknown parameter 'guidance.nope'$"):
        run_config('case1', overrides={'controller': {'guidance.nope': 0.05}})
