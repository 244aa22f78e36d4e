"""Physics invariants of the 4-DOF model (docs/model.md)."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_afhsmc.core import dynamics as dyn
from auv_afhsmc.core.integrators import euler_step, integrate, rk4_step
from auv_afhsmc.core.plant import Plant
from auv_afhsmc.core.vehicle import VehicleParams, default_vehicle

RNG = np.random.default_rng(7)


@pytest.fixture(scope='module')
def veh():
    return default_vehicle()


def test_mass_matrix_symmetric_positive_definite(veh):
    assert np.allclose(veh.M, veh.M.T)
    assert np.all(np.linalg.eigvalsh(veh.M) > 0)
    # the parallel-axis term: yaw inertia about the origin
    assert veh.M_RB[3, 3] == pytest.approx(1.57 + 18.5 * 0.5)
    assert veh.M[3, 3] == pytest.approx(1.57 + 18.5 * 0.5 + 2.15)


def test_mass_about_origin_without_parallel_axis_would_be_indefinite():
    m, xg, yg, iz = 18.5, 0.5, 0.5, 1.57
    bad = np.array([[m, 0, 0, -m * yg], [0, m, 0, m * xg], [0, 0, m, 0],
                    [-m * yg, m * xg, 0, iz]])
    assert np.min(np.linalg.eigvalsh(bad)) < 0


@pytest.mark.parametrize('which', ['M_RB', 'M_A', 'M'])
def test_coriolis_is_skew_and_does_no_work(veh, which):
    M = getattr(veh, which)
    for _ in range(50):
        nu = RNG.normal(0, 2, 4)
        C = dyn.coriolis_matrix(M, nu)
        assert np.allclose(C, -C.T)
        assert nu @ C @ nu == pytest.approx(0.0, abs=1e-12)
        assert np.allclose(C @ nu, dyn.coriolis(M, nu))


def test_damping_is_dissipative(veh):
    for _ in range(200):
        nu = RNG.normal(0, 1, 4) * RNG.choice([1e-3, 1, 5])
        D = dyn.damping_matrix(nu, veh)
        assert nu @ D @ nu > 0
        assert np.allclose(D @ nu, dyn.damping(nu, veh))
    assert dyn.damping_matrix(np.zeros(4), veh)[1, 3] == pytest.approx(1.03)


def test_kinetic_energy_never_rises_without_input(veh):
    x = dyn.state_vector([0, 0, 0, 0.3], [1.5, -0.4, 0.6, 0.5])
    u = np.zeros(veh.n_act + 7)
    energy = [dyn.kinetic_energy(x[4:8], veh)]
    for k in range(3000):
        x = rk4_step(dyn.plant_rhs, k * 0.01, x, u, 0.01, veh)
        energy.append(dyn.kinetic_energy(x[4:8], veh))
    d = np.diff(energy)
    assert np.all(d <= 1e-12)
    assert energy[-1] < 0.2 * energy[0]


def test_rk4_matches_solve_ivp(veh):
    """RK4 (dt 0.01) and an adaptive reference (rtol 1e-9) agree within 1e-6 over 20 s."""
    dt = 0.01
    x = dyn.state_vector([0, 0, 0, 0], [0, 0, 0, 0])
    x_ref = x.copy()
    seg = np.random.default_rng(3)
    t = 0.0
    for _ in range(20):  # 20 one-second segments of varied input, current and waves
        u = np.concatenate((seg.uniform(-1, 1, 3) * [30, 30, 8], seg.uniform(-0.2, 0.2, 3),
                            seg.uniform(-2, 2, 4)))
        x = integrate(dyn.plant_rhs, t, x, u, 1.0, dt, veh)
        sol = solve_ivp(lambda tt, xx: dyn.plant_rhs(tt, xx, u, veh), (t, t + 1.0), x_ref,
                        method='DOP853', rtol=1e-9, atol=1e-12)
        x_ref = sol.y[:, -1]
        t += 1.0
    assert np.max(np.abs(x - x_ref)) < 1e-6
    # and the reference is not trivial: the vehicle really moved
    assert np.linalg.norm(x_ref[:2]) > 1.0


def test_rk4_beats_euler(veh):
    x0 = dyn.state_vector([0, 0, 0, 0], [1, 0, 0, 0.5])
    u = np.zeros(veh.n_act + 7)
    ref = integrate(dyn.plant_rhs, 0, x0, u, 5.0, 0.001, veh)
    e_rk4 = np.abs(integrate(dyn.plant_rhs, 0, x0, u, 5.0, 0.05, veh) - ref).max()
    e_eul = np.abs(integrate(dyn.plant_rhs, 0, x0, u, 5.0, 0.05, veh, euler_step) - ref).max()
    assert e_rk4 < 1e-3 * e_eul


def test_rhs_does_not_mutate_inputs(veh):
    x = dyn.state_vector([1, 2, 3, 0.4], [0.5, 0.1, 0.2, 0.3], [1, 2, 3])
    u = np.arange(10, dtype=float)
    x0, u0 = x.copy(), u.copy()
    dyn.plant_rhs(0.0, x, u, veh)
    rk4_step(dyn.plant_rhs, 0.0, x, u, 0.01, veh)
    assert np.array_equal(x, x0) and np.array_equal(u, u0)


def test_nominal_acceleration_is_the_still_water_plant(veh):
    """What a controller expects of its wrench (the current's estimate compares it with the
    measured motion) is the plant's acceleration in still water, with the actuators settled
    on the command: C of M_RB + M_A at nu equals C_RB at nu plus C_A at nu_r = nu."""
    vp = dyn.pack_vehicle(veh)
    for _ in range(20):
        nu = RNG.uniform(-0.5, 0.5, 4)
        a = RNG.uniform(-5.0, 5.0, 3)
        x = dyn.state_vector(RNG.uniform(-5.0, 5.0, 4), nu, a)
        plant = dyn.plant_rhs(0.0, x, np.concatenate((a, np.zeros(7))), veh)
        expected = np.empty(4)
        dyn.nominal_accel_kernel(vp, nu, veh.B @ a, expected)
        assert np.allclose(plant[4:8], expected, rtol=1e-9, atol=1e-12)


def test_depth_reachable_with_heave_input():
    p = Plant({'vehicle.actuator_lag': [0.0, 0.0, 0.0]})
    p.set_command(np.array([0.0, 0.0, -10.0, 0.0]))
    p.advance(5.0)
    assert p.output().eta[2] < -3.0


def test_saturation_and_lag():
    p = Plant()
    p.set_command(np.array([100.0, 0.0, -100.0, 50.0]))
    p.advance(0.1)  # one time constant
    out = p.output().applied
    assert out[0] == pytest.approx(40 * (1 - math.exp(-1)), rel=1e-3)
    p.advance(2.0)
    assert np.allclose(p.output().applied, [40, 0, -40, 10], atol=1e-3)


def test_drifts_with_the_current():
    """Moving with the current there is no relative flow: the vehicle keeps drifting, and the
    disturbance (against a still-water model) is exactly the still-water drag it cancels."""
    p = Plant({'current.speed': 0.2, 'current.direction': math.pi / 2,
               'initial_twist': [0.0, 0.2, 0.0, 0.0]})
    assert np.allclose(p.output().disturbance, [0, 0.08 * 0.2 + 0.62 * 0.2 ** 2, 0, 0])
    p.advance(10.0)
    assert p.output().eta[1] == pytest.approx(2.0, abs=1e-6)
    q = Plant({'current.speed': 0.2})
    assert q.output().disturbance[0] > 0  # the current pushes a vehicle at rest
    q.advance(60.0)
    assert q.output().nu[0] == pytest.approx(0.2, abs=0.01)


def test_net_buoyancy_floats_up():
    p = Plant({'vehicle.Z_0': 2.0})
    p.advance(5.0)
    assert p.output().eta[2] > 0.5


def test_yaw_wrapping():
    assert dyn.wrap_angle(math.pi) == pytest.approx(math.pi)
    assert dyn.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert dyn.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert np.allclose(dyn.wrap_angle(np.array([0.1, 2 * math.pi + 0.1])), [0.1, 0.1])
    p = Plant({'initial_pose': [0, 0, 0, 3.1], 'initial_twist': [0, 0, 0, 0.5],
               'vehicle.actuator_lag': [0.0, 0.0, 0.0]})
    p.set_command(np.array([0, 0, 0, 12.32 * 0.5]))
    p.advance(2.0)
    assert -math.pi < p.output().eta[3] <= math.pi


def test_environment_is_deterministic_for_a_seed():
    cfg = {'seed': 5, 'current.speed': 0.1, 'current.gm_sigma': 0.05, 'current.gm_tau': 5.0,
           'waves.amplitude': [2.0, 2.0, 1.0, 0.5], 'noise.position_std': 0.01}
    a, b, c = Plant(cfg), Plant(cfg), Plant({**cfg, 'seed': 6})
    for p in (a, b, c):
        p.advance(20.0)
    assert np.array_equal(a.output().eta, b.output().eta)
    assert not np.allclose(a.output().eta, c.output().eta)


@pytest.mark.parametrize('bad, why', [
    ({'m': -1.0}, 'm'),
    ({'m': 'heavy'}, 'm'),
    ({'I_z': 0.0}, 'I_z'),
    ({'Y_v_dot': 30.0}, 'positive definite'),
    ({'B': [1.0, 0.0, 0.0]}, 'B'),
    ({'actuator_limits': [1.0, 2.0]}, 'actuator_limits'),
    ({'Y_r': -5.0}, 'dissipative'),
    ({'no_such': 1.0}, 'no_such'),
])
def test_bad_parameters_raise_a_clear_error(bad, why):
    with pytest.raises(ValueError, match=why):
        VehicleParams.from_dict(bad)


def test_bad_plant_parameters():
    with pytest.raises(ValueError, match='initial_pose'):
        Plant({'initial_pose': [0, 0]})
    with pytest.raises(ValueError, match='mode'):
        Plant({'mode': 'fast'})
    with pytest.raises(ValueError, match='wrench'):
        Plant().set_command(np.array([np.nan, 0, 0, 0]))


def test_plant_rhs_refuses_an_input_or_state_of_the_wrong_length(veh):
    """The compiled kernel does not check bounds; a 3-entry u (the commands alone) was read
    past its end as current and waves."""
    x = np.zeros(11)
    with pytest.raises(ValueError, match='u 10'):
        dyn.plant_rhs(0.0, x, np.zeros(3), veh)
    with pytest.raises(ValueError, match='x needs 11'):
        dyn.plant_rhs(0.0, np.zeros(8), np.zeros(10), veh)


def test_naive_reference_model_agrees_with_the_plant_rhs(veh):
    from auv_afhsmc.core.reference import naive_rhs
    rng = np.random.default_rng(3)
    for _ in range(50):
        x = np.concatenate((rng.normal(0, 3, 4), rng.normal(0, 1, 4), rng.normal(0, 10, 3)))
        u = np.concatenate((rng.normal(0, 30, 3), rng.normal(0, 0.3, 3), rng.normal(0, 2, 4)))
        assert np.allclose(naive_rhs(0.0, x, u, veh), dyn.plant_rhs(0.0, x, u, veh),
                           rtol=1e-10, atol=1e-10)


def test_the_published_forces_agree_with_the_matrix_form(veh):
    """measure_kernel's applied and environmental wrenches against actuator_output and
    disturbance_wrench, built from the matrices C_A(nu_r), D(nu_r) and M_A."""
    rng = np.random.default_rng(4)
    vp = dyn.pack_vehicle(veh)
    for _ in range(50):
        x = np.concatenate((rng.normal(0, 3, 4), rng.normal(0, 1, 4), rng.normal(0, 10, 3)))
        u = np.concatenate((rng.normal(0, 30, 3), rng.normal(0, 0.3, 3), rng.normal(0, 2, 4)))
        out = np.empty((dyn.N_MEASUREMENT, 4))      # every row: the kernel checks no bounds
        dyn.measure_kernel(x, u, vp, np.zeros(8), out)
        assert np.allclose(out[dyn.M_APPLIED], veh.B @ dyn.actuator_output(x[8:], u[:3], veh))
        assert np.allclose(out[dyn.M_DISTURBANCE], dyn.disturbance_wrench(x, u, veh),
                           rtol=1e-10, atol=1e-10)
        assert np.allclose(out[dyn.M_ETA_TRUE], x[:4]) and np.allclose(out[dyn.M_NU], x[4:8])


def test_the_vehicle_is_a_puck_turning_at_speed_does_not_turn_the_velocity():
    """docs/model.md item 6: at cruise the net force is along the bow and vanishes, so a
    turn of the bow leaves the world velocity's direction (the course) almost unchanged."""
    plant = Plant({'initial_twist': [1.0, 0.0, 0.0, 0.0]})
    cruise = plant.vehicle.d_lin[0] * 1.0 + plant.vehicle.d_quad[0] * 1.0
    plant.set_command(np.array([cruise, 0.0, 0.0, 0.0]))
    plant.advance(2.0)
    # turn the bow by about 1 rad in 4 s while keeping the cruise thrust
    plant.set_command(np.array([cruise, 0.0, 0.0, 4.0]))
    plant.advance(4.0)
    out = plant.output()
    u, v = out.nu[0], out.nu[1]
    course = out.eta[3] + math.atan2(v, u)
    assert out.eta[3] > 0.8                       # the bow did turn
    assert abs(course) < 0.35 * out.eta[3]        # the course stayed behind
    assert abs(v) > 0.4                           # the turn became sway


def test_a_yaw_moment_from_rest_does_not_accelerate_the_pivot_point():
    from auv_afhsmc.core.guidance import pivot_point
    veh = default_vehicle()
    px, py = pivot_point(veh.M_inv)
    x = dyn.state_vector(np.zeros(4), np.zeros(4), [0.0, 0.0, 10.0])
    u = np.concatenate(([0.0, 0.0, 10.0], np.zeros(3), np.zeros(4)))
    xd = dyn.plant_rhs(0.0, x, u, veh)
    u_dot, v_dot, r_dot = xd[4], xd[5], xd[7]
    assert abs(r_dot) > 1.0
    assert abs(u_dot - r_dot * py) < 1e-9 and abs(v_dot + r_dot * px) < 1e-9


def test_the_free_wave_response_matches_the_wave_force_integrated_twice():
    """Environment.wave_free_response_rms against the published wave force, integrated twice
    over ten minutes (the zero-mean motion of a free mass)."""
    from auv_afhsmc.core.disturbance import Environment, EnvironmentParams
    env = Environment(EnvironmentParams(wave_amplitude=(2.0, 2.0, 0.0, 0.5), seed=4))
    t = np.arange(0.0, 3000.0, 0.05)
    for dof, inertia in ((0, 18.5), (1, 19.35), (3, 13.0)):
        f = np.array([env.waves(float(ti))[dof] for ti in t]) / inertia
        # in the frequency domain: x = -F / w^2 (the free response has no mean or drift; the
        # waves have periods of 8 s +- 40 %, so nothing below 0.3 rad/s is theirs)
        spec = np.fft.rfft(f)
        w = 2.0 * np.pi * np.fft.rfftfreq(len(t), t[1] - t[0])
        low = w < 0.3
        spec[low] = 0.0
        spec[~low] /= -w[~low] ** 2
        x = np.fft.irfft(spec, len(t))
        assert env.wave_free_response_rms(dof, inertia) == pytest.approx(np.std(x), rel=0.03)
        # over a window: the same sum, sampled there (here the whole run, the same value)
        assert env.wave_free_response_rms(dof, inertia, (0.0, 3000.0)) == \
            pytest.approx(np.std(x), rel=0.03)
