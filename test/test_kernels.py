"""The compiled kernels: the compiled loop, the Python loop and plain Python agree."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from auv_afhsmc.core import jit
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.simulation import simulate

FIELDS = ('eta', 'nu', 'eta_d', 'wrench', 'applied', 'disturbance', 'diagnostics')
NOISY = {'current.speed': 0.2, 'current.direction': 1.0, 'current.gm_sigma': 0.02,
         'noise.position_std': 0.01, 'noise.yaw_std': 0.002, 'noise.velocity_std': 0.005}


@pytest.mark.parametrize('case,law,plant,duration', [
    ('case1', 'afhsmc', {}, 40.0),
    ('case1', 'afhsmc', NOISY, 40.0),
    ('case1', 'pid', NOISY, 20.0),
    ('case1', 'smc', {}, 20.0),
    ('case2', 'hsmc', {}, 30.0),
])
def test_the_compiled_loop_is_the_python_loop(case, law, plant, duration):
    """simulate() runs the whole loop in run_kernel unless a hook wants each step; the two
    must give the same run, to the last bit (same kernels, same random draws, same order)."""
    cfg = run_config(case, overrides={'plant': plant, 'controller': {'law': law}})
    fast = simulate(cfg, duration, compiled=True)
    seen = []
    slow = simulate(cfg, duration, hook=seen.append)
    assert len(seen) == len(slow.t) == len(fast.t)
    assert np.array_equal(fast.t, slow.t)
    for name in FIELDS:
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
    assert np.any(fast.wrench != 0.0)


def test_the_compiled_loop_refuses_what_it_cannot_run():
    cfg = run_config('case1', overrides={'trajectory': {'case': 'waypoints',
                                                        'waypoints': [1, 0, 0, 0]}})
    with pytest.raises(ValueError, match='compiled loop'):
        simulate(cfg, 1.0, compiled=True)
    assert len(simulate(cfg, 1.0).t) == 101          # waypoints take the Python loop


def test_progress_is_reported_from_the_compiled_loop():
    seen = []
    simulate(run_config('case1'), 20.0, progress=seen.append)
    assert seen[0] == 0.0 and seen[-1] >= 15.0 and seen == sorted(seen)


@pytest.mark.skipif(not jit.ENABLED, reason='numba is not installed: nothing to compare')
def test_plain_python_kernels_give_the_compiled_result(tmp_path):
    """AUV_AFHSMC_JIT=0 (or no numba) runs the same kernel source as Python."""
    code = ('import json, sys; import numpy as np; from auv_afhsmc.core import jit; '
            'from auv_afhsmc.core.config import run_config; '
            'from auv_afhsmc.core.simulation import simulate; '
            f'r = simulate(run_config("case1", overrides={{"plant": {NOISY!r}}}), 3.0); '
            'np.save(sys.argv[1], np.hstack([r.eta, r.wrench, r.diagnostics])); '
            'print(json.dumps(jit.ENABLED))')
    out = tmp_path / 'py.npy'
    env = dict(os.environ, AUV_AFHSMC_JIT='0')
    res = subprocess.run([sys.executable, '-c', code, str(out)], env=env, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout) is False
    r = simulate(run_config('case1', overrides={'plant': NOISY}), 3.0)
    compiled = np.hstack([r.eta, r.wrench, r.diagnostics])
    assert np.allclose(np.load(out), compiled, rtol=0, atol=1e-9)


@pytest.mark.skipif(not jit.ENABLED, reason='numba is not installed: nothing is cached')
def test_an_edit_of_a_callee_module_is_not_hidden_by_the_cache(tmp_path):
    """numba keys a cached function on its own file; the compiled loop (simulation.py) calls
    the guidance (guidance/thrust.py, in a subpackage). An edit of the guidance alone must
    change the compiled loop's result, which jit.cache_dir's digest of every core source, its
    subpackages' too, ensures."""
    import shutil
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(jit.__file__)))
    copy = tmp_path / 'auv_afhsmc'
    shutil.copytree(pkg, copy, ignore=shutil.ignore_patterns('__pycache__'))
    shutil.copytree(os.path.join(os.path.dirname(pkg), 'config'), tmp_path / 'config')
    code = ('from auv_afhsmc.core.config import run_config; '
            'from auv_afhsmc.core.simulation import simulate; '
            'print(repr(float(simulate(run_config("case1"), 2.0).wrench[-1, 3])))')

    def yaw_moment() -> float:
        res = subprocess.run([sys.executable, '-c', code], cwd=tmp_path, capture_output=True,
                             text=True, timeout=300, env=dict(os.environ, PYTHONPATH=''))
        assert res.returncode == 0, res.stderr
        return float(res.stdout)
    before = yaw_moment()
    guidance = copy / 'core' / 'guidance' / 'thrust.py'
    text = guidance.read_text()
    line = '    r_ref = max(-p.r_max, min(p.r_max, r_ref))\n'
    assert line in text
    guidance.write_text(text.replace(line, line + '    r_ref = 0.0\n'))
    assert yaw_moment() != before


def test_prune_caches_keeps_the_current_and_the_newest_others(tmp_path, monkeypatch):
    current = tmp_path / 'numba-current'
    current.mkdir()
    for i, name in enumerate(('numba-old', 'numba-mid', 'numba-new')):
        d = tmp_path / name
        d.mkdir()
        (d / 'k.nbi').write_text('x')
        os.utime(d, (1000.0 + i, 1000.0 + i))
    (tmp_path / 'other').mkdir()
    monkeypatch.setattr(jit, '_CACHE_DIR', str(current))
    removed = jit.prune_caches(keep=1)
    assert sorted(os.path.basename(p) for p in removed) == ['numba-mid', 'numba-old']
    assert sorted(os.listdir(tmp_path)) == ['numba-current', 'numba-new', 'other']


@pytest.mark.skipif(not jit.ENABLED, reason='numba is not installed or is disabled')
def test_the_kernels_of_a_period_allocate_nothing_and_count_no_references():
    """A kernel that makes no array is compiled without numba's runtime: its reference counts
    were some 45 % of a period of the compiled loop (jit's docstring). Every kernel a period
    of the compiled loop runs is such a kernel; the loop itself makes its arrays once."""
    from auv_afhsmc.core import allocation, control, dynamics, plant, rest, trajectory
    from auv_afhsmc.core.guidance import dispatch, legs, line, thrust
    from auv_afhsmc.core.laws import ismc, pid, sliding
    from auv_afhsmc.core.simulation import run_kernel
    lean = (dynamics.measure_kernel, dynamics.rk4_step_kernel, plant.advance_into_kernel,
            trajectory.reference_kernel, trajectory.extrapolate_kernel, control.finish_kernel,
            dispatch.guidance_kernel, thrust.thrust_kernel, thrust.note_wrench_kernel,
            legs._leg_kernel, line.line_kernel, allocation.allocate_kernel, rest.rest_kernel,
            rest.bands_kernel)
    assert [k.targetoptions['_nrt'] for k in lean] == [False] * len(lean)
    assert [k.allocates for k in (sliding.sliding_kernel, pid.pid_kernel, ismc.ismc_kernel)] \
        == [False] * 3
    assert plant.advance_kernel.targetoptions['_nrt'] and run_kernel.allocates


@pytest.mark.skipif(not jit.ENABLED, reason='numba is not installed or is disabled')
def test_a_period_of_the_compiled_loop_makes_no_array():
    """numba's own count of the arrays made: a run of 50 s makes as many as one of 5 s, give
    or take the rest's coast checks, which integrate the model on arrays of their own (a
    period that made one array would make 4500 more)."""
    code = '''
from numba.core.runtime import rtsys
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.simulation import simulate
for law in ('afhsmc', 'ismc', 'pid'):
    for vehicle in ('paper', 'remus100'):
        cfg = run_config('case1', overrides={'controller': {'law': law}}, vehicle=vehicle)
        simulate(cfg, 1.0)
        made = []
        for duration in (5.0, 50.0):
            before = rtsys.get_allocation_stats().alloc
            simulate(cfg, duration)
            made.append(rtsys.get_allocation_stats().alloc - before)
        print(law, vehicle, made[0], made[1])
'''
    env = dict(os.environ, NUMBA_NRT_STATS='1')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                         timeout=600, check=True).stdout.split('\n')
    rows = [line.split() for line in out if line]
    assert len(rows) == 6
    for law, vehicle, short, long in rows:
        assert int(long) - int(short) <= 10, (law, vehicle, short, long)
