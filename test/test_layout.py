"""The named layouts of the packed arrays (core/layout.py) held against their packers."""
import numpy as np
import pytest

from auv_afhsmc.core import control, disturbance, dynamics, rest
from auv_afhsmc.core.config import plant_vehicle, run_config
from auv_afhsmc.core.guidance import params as gparams
from auv_afhsmc.core.guidance.layout import Geometry
from auv_afhsmc.core.laws import make_law
from auv_afhsmc.core.layout import Layout
from auv_afhsmc.core.plant import Plant
from auv_afhsmc.core.schema import PLANT, resolve


def test_a_layout_gives_offsets_and_packs_only_what_it_declares():
    lay = Layout('demo', ('a', ('b', 3), 'c', ('rest', -1)))
    assert lay.offsets == {'a': 0, 'b': 1, 'c': 4, 'rest': 5} and lay.size == 5
    v = lay.pack({'a': 1, 'b': [2, 3, 4], 'c': 5, 'rest': [6, 7]})
    assert v.tolist() == [1, 2, 3, 4, 5, 6, 7]
    assert lay.unpack(v, 2)['rest'].tolist() == [6, 7] and v[lay.slice('b')].tolist() == [2, 3, 4]
    with pytest.raises(ValueError, match='missing'):
        lay.pack({'a': 1})
    with pytest.raises(ValueError, match='b has 2 floats'):
        lay.pack({'a': 1, 'b': [2, 3], 'c': 5, 'rest': []})
    with pytest.raises(ValueError, match='twice'):
        Layout('x', ('a', 'a'))
    with pytest.raises(ValueError, match='last'):
        Layout('x', (('a', -1), 'b'))


@pytest.mark.parametrize('vehicle', ['paper', 'remus100', 'bluerov2_heavy'])
def test_the_packed_vehicle_is_its_layout(vehicle):
    p = plant_vehicle(run_config('case1', vehicle=vehicle))
    vp = dynamics.pack_vehicle(p)
    fixed = dynamics.VEHICLE_PACK.unpack(vp, len(vp) - dynamics.VEHICLE_PACK.size)
    assert fixed['n'][0] == p.n_act and fixed['d_vr'][0] == p.d_vr and fixed['Z_0'][0] == p.Z_0
    for name in ('M_RB', 'M_A', 'M_inv', 'M', 'd_lin', 'd_quad'):
        assert np.array_equal(fixed[name], np.ravel(getattr(p, name))), name
    n, tail = p.n_act, fixed['actuators']
    for name in dynamics.ACTUATORS.names:
        part = tail[dynamics.ACTUATORS.at(name) * n:][:dynamics.ACTUATORS.sizes[name] * n]
        assert np.array_equal(part, np.ravel(getattr(p, name))), name
    assert len(tail) == sum(dynamics.ACTUATORS.sizes.values()) * n


def test_the_packed_environment_and_the_measurement_rows_are_their_layouts():
    values = resolve(PLANT, {'current.speed': 0.3, 'current.direction': 1.1,
                             'current.vertical': -0.05, 'current.gm_sigma': 0.02,
                             'current.gm_tau': 40.0, 'waves.amplitude': [1.0, 2.0, 3.0, 4.0],
                             'waves.components': 3})
    env = disturbance.Environment(disturbance.EnvironmentParams.from_plant(values))
    got = disturbance.ENV_PACK.unpack(env.packed, 2 * 4 * 3)
    assert [got[f][0] for f in ('speed', 'direction', 'vertical', 'gm_sigma', 'gm_tau', 'k')] \
        == [0.3, 1.1, -0.05, 0.02, 40.0, 3.0]
    assert np.allclose(got['amp'], np.array([1.0, 2.0, 3.0, 4.0]) / np.sqrt(3))
    assert env.state.size == disturbance.ENV_STATE.size
    plant = Plant({'initial_pose': [1.0, 2.0, -3.0, 0.5], 'initial_twist': [0.1, 0.0, 0.0, 0.0]})
    out = plant.output()
    assert out.eta_true.tolist() == [1.0, 2.0, -3.0, 0.5] and out.nu[0] == 0.1
    assert dynamics.MEASUREMENT.names[:5] == ('eta', 'nu', 'applied', 'disturbance', 'eta_true')
    assert out.applied.shape == out.disturbance.shape == (4,)


def test_the_law_state_guidance_output_and_geometry_are_their_layouts():
    law = make_law({})
    assert law.state.size == control.LAW_STATE.size == control.N_LAW_STATE
    assert control.LAW_STATE.sizes['rest'] == rest.REST_STATE.size
    assert law.state[control.L_KF] == law.constant('sliding.k_fixed')   # reset puts it there
    go = np.zeros(gparams.OUTPUT.size)
    gparams.set_output_kernel(go, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1.0, 0.0)
    out = gparams.output_of(go)
    assert (out.u_ref, out.u_dot_ref, out.r_ref, out.psi_ref, out.v_ref, out.dist,
            out.cross_track, out.reverse, out.coast) == (1, 2, 3, 4, 5, 6, 7, True, False)
    g = law.guidance
    assert isinstance(g.geo, Geometry)
    assert (g.geo.mass, g.geo.dt, g.geo.px, g.geo.py, g.geo.drift) == \
        (g.mass, g.dt, g.pivot[0], g.pivot[1], g.drift)
    assert control.DIAGNOSTICS.names == control.STATE_FIELDS


def test_each_guidance_mode_names_its_own_fields_and_they_tile_the_state():
    """The thrust direction's modes each have a layout of named fields (issue 14), placed in
    the one vector the kernels take: every field at its own index, none outside its mode."""
    from auv_afhsmc.core.guidance import layout as gl
    modes = {'shared': gl.SHARED, 'legs': gl.LEGS, 'keep': gl.KEEP, 'current': gl.CURRENT,
             'track': gl.TRACK}
    seen = set()
    for mode, fields in modes.items():
        at = gl.STATE.slice(mode)
        for f in fields.names:
            i = getattr(gl, '_' + f.upper())
            assert at.start <= i < at.stop and i not in seen, (mode, f)
            seen.add(i)
    for f in gl.WORK.names:                     # a period's working rows, 4 floats each
        i, at = getattr(gl, '_W_' + f.upper()), gl.STATE.slice('work')
        assert at.start <= i and i + 4 <= at.stop and not seen & set(range(i, i + 4)), f
        seen.update(range(i, i + 4))
    assert seen == set(range(gl.STATE.at('line'))) and gl._LINE == len(seen)
    assert gl._INT_Y == gl._INT_X + 1            # the integral is read as one slice
