"""Seed 002's telescopic biped (flexdyn.walkers.telescopic_biped) under output-following control,
and the gait descriptors (flexdyn.gait): its impact posture against the law of cosines, its steady
speed against the seed's published 1.31 m/s, its step length against eq 44, its outputs against
the desired trajectories, the energy theorem over a step, and the pinned (bilateral) stance foot
against a real one."""
import numpy as np
import pytest

import flexdyn
from flexdyn import gait, walkers

ALPHA = 0.6


def run(db=0.05, k=0.0, steps=20, pinned=False, omega0=1.2):
    w = walkers.telescopic_biped(pinned_feet=pinned)
    q0, _ = walkers.telescopic_impact_posture(w, db, ALPHA)
    v0 = walkers.rigid_rotation_velocity(w, q0, omega0)
    ctrl = walkers.telescopic_biped_controller(w, delta_b=db, alpha=ALPHA, k_ankle=k)
    t = np.linspace(0, 0.5 * steps, 500 * steps + 1)
    res = flexdyn.simulate(w.model, q0, v0, t, controller=ctrl, method="cvode", rtol=1e-10, atol=1e-11)
    return w, ctrl, res


def test_impact_posture_has_both_feet_on_the_ground_a_step_apart():
    w = walkers.telescopic_biped()
    for db in (0.0, 0.02, 0.07):
        q, dx = walkers.telescopic_impact_posture(w, db, ALPHA)
        l1, l2 = 1.0 - db, 1.0 + db
        assert dx == pytest.approx(np.sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * np.cos(ALPHA)), rel=1e-14)
        p1 = gait.contact_position(w.model, q, "foot1")
        p2 = gait.contact_position(w.model, q, "foot2")
        assert np.allclose(p1, [0, 0, 0], atol=1e-12)
        assert np.allclose(p2, [-dx, 0, 0], atol=1e-12)
        th1, th2 = w.leg_angles(q)
        assert th1 - th2 == pytest.approx(-ALPHA)


@pytest.fixture(scope="module")
def steady_gait():
    w, ctrl, res = run()
    return w, ctrl, res, gait.gait(w.model, res)


def test_steady_gait_walks_at_the_seeds_speed_with_the_eq44_step(steady_gait):
    w, _, res, g = steady_gait
    assert g.converged(1e-6, 3)
    s = g.last()
    _, dx = walkers.telescopic_impact_posture(w, 0.05, ALPHA)
    assert s.length == pytest.approx(dx, rel=1e-6)  # the strike happens in the designed posture
    assert abs(s.speed - 1.31) < 0.005  # seed 002 §4.3: "1.31 m/s" (two decimals)
    # every heel strike hands the stance over: the trailing foot leaves, nothing slips
    kinds = [(e.kind, e.contact_name) for e in res.events]
    assert all(kd in ("touchdown", "lift_off") for kd, _ in kinds)
    assert sum(kd == "touchdown" for kd, _ in kinds) == len(g.steps) + 1


def test_outputs_follow_the_step_relative_trajectories(steady_gait):
    w, ctrl, res, g = steady_gait
    t, q = np.asarray(res.t), np.asarray(res.q)
    b = w.b
    for s in g.steps[2:5]:
        stance = 1 if s.stance == "foot1" else 2
        C, _ = w.stance_outputs(stance)
        sel = (t > s.t_start + 1e-6) & (t < s.t_end - 1e-6)
        tau = t[sel] - s.t_start
        y = (C @ q[sel].T).T
        # once every trajectory has settled (tau > 0.4 s) the outputs hold the impact posture
        done = tau > 0.4 + 1e-9
        assert np.allclose(y[done, 0], b + 0.05, atol=1e-7)
        assert np.allclose(y[done, 1], b - 0.05, atol=1e-7)
        assert np.allclose(y[done, 2], ALPHA, atol=1e-7)
        assert np.all(np.diff(y[~done, 0]) > -1e-9)  # the stance leg only extends
        # and before, the desired trajectories of the step (built here from their parameters)
        d = flexdyn.StackedTrajectory([
            flexdyn.PointToPointTrajectory([b - 0.05], [b + 0.05], 0.4),
            flexdyn.PointToPointTrajectory([b + 0.05], [b - 0.05], 0.3),
            flexdyn.PointToPointTrajectory([-ALPHA], [ALPHA], 0.4)])
        yd = np.array([d(x)[0] for x in tau])
        assert np.abs(y - yd).max() < 1e-6


def test_energy_theorem_over_a_step(steady_gait):
    """The inputs' net work over a step (integral of u . v) is the rise of K + P from just after one
    strike to just before the next, and in the steady gait it equals what the strike dissipates."""
    w, _, res, g = steady_gait
    t, u, v = np.asarray(res.t), np.asarray(res.u), np.asarray(res.v)
    p = np.einsum("ij,ij->i", u, v)
    s = g.steps[-2]
    sel = (t > s.t_start) & (t < s.t_end)
    # trapezoid on the 1 ms outputs inside the step, plus the partial intervals at both ends
    work = np.trapezoid(p[sel], t[sel]) if hasattr(np, "trapezoid") else np.trapz(p[sel], t[sel])
    i0, i1 = np.nonzero(sel)[0][[0, -1]]
    work += p[i0] * (t[i0] - s.t_start) + p[i1] * (s.t_end - t[i1])
    rise = s.energy_before_strike - s.energy_after_strike
    assert work == pytest.approx(rise, rel=2e-3)
    assert s.strike_loss == pytest.approx(rise, rel=1e-5)  # steady: what is put in is lost at the strike


def test_mechanical_energy_of_the_rimless_wheel_is_the_closed_form():
    wh = walkers.rimless_wheel(mass=2.0, leg_length=1.0, spokes=8, slope=0.05, hub_inertia=0.3)
    q0, v0 = walkers.rimless_wheel_state(wh, omega=1.1)
    K, P = gait.mechanical_energy(wh.model.robot, q0, v0)
    assert K == pytest.approx(0.5 * (0.3 + 2.0) * 1.1 ** 2, rel=1e-12)
    assert P == pytest.approx(2.0 * 9.81 * q0[1], rel=1e-12)


def test_a_rimless_wheel_with_a_point_hub_carries_the_pendulums_load():
    """hub_inertia = 0: a point mass on massless spokes, at rest on one foot at psi from the vertical,
    loads its foot with m g cos(psi) along the spoke: m g cos^2(psi) normal, m g cos psi sin psi
    tangential (friction holding it)."""
    wh = walkers.rimless_wheel(mass=2.0, leg_length=1.0, spokes=6, slope=0.0, hub_inertia=0.0)
    q0, v0 = walkers.rimless_wheel_state(wh, omega=0.0)
    d = wh.model.create_data()
    flexdyn.contact_forward_dynamics(wh.model, d, q0, v0, np.zeros(3), {"foot0": "stick"})
    psi, mg = -wh.half_angle, 2.0 * 9.81
    assert d.normal_force[0] == pytest.approx(mg * np.cos(psi) ** 2, rel=1e-6)
    assert abs(d.tangential_force[0, 0]) == pytest.approx(mg * np.cos(psi) * abs(np.sin(psi)), rel=1e-6)


def test_a_bilateral_foot_pulls_where_a_unilateral_one_lifts_off():
    """A rimless wheel spun fast about its stance foot: the centripetal force m w^2 l exceeds
    m g cos(psi), so a real foot lifts off at once; a bilateral one holds, pulling with the rigid
    pendulum's reaction m (g + a_z), a = -w^2 l r + (m g l sin psi / J) l t (r from the foot to the
    hub, t normal to it), until the next foot lands and releases it."""
    res = {}
    for bilateral in (False, True):
        wh = walkers.rimless_wheel(mass=2.0, leg_length=1.0, spokes=6, slope=0.0, hub_inertia=0.2)
        if bilateral:
            cm = flexdyn.ContactModel(wh.model.robot)
            for k in range(wh.spokes):
                c = wh.model.contact(k)
                cm.add_contact(c["name"], c["frame"], point=c["point"], normal=c["normal"], bilateral=True)
            wh.model = cm
        q0, v0 = walkers.rimless_wheel_state(wh, omega=5.0)
        res[bilateral] = (wh, flexdyn.simulate(wh.model, q0, v0, np.linspace(0, 0.3, 301), method="erk", rtol=1e-11,
                                               atol=1e-12))
    wh, r = res[False]
    assert r.events[0].kind == "lift_off" and r.events[0].contact_name == "foot0" and r.events[0].t == 0
    wh, r = res[True]
    psi, m, l, w0 = -wh.half_angle, 2.0, 1.0, 5.0
    alpha = m * 9.81 * l * np.sin(psi) / (0.2 + m * l * l)
    a_z = -w0 ** 2 * l * np.cos(psi) - alpha * l * np.sin(psi)
    assert m * (9.81 + a_z) < 0
    assert r.normal_force[0, 0] == pytest.approx(m * (9.81 + a_z), rel=1e-9)
    first = r.events[0]
    assert first.kind == "touchdown" and first.contact_name != "foot0"
    assert r.events[1].kind == "lift_off" and "bilateral: released as" in r.events[1].cause
    before = np.asarray(r.t) < first.t
    hub_to_foot = np.hypot(np.asarray(r.q)[before, 0], np.asarray(r.q)[before, 1])
    assert np.allclose(hub_to_foot, 1.0, atol=1e-9)  # held at the leg's length while it pulls


def test_the_seeds_model_walks_where_real_feet_trip():
    """db = 0.02, k = 20: with real feet the swing foot scuffs the ground mid-swing and the robot
    trips (a named SimulationError, not a hang); the seed's model (the swing foot may not land
    before the hip angle settles at T_H) walks on, each step longer than T_H."""
    with pytest.raises(flexdyn.SimulationError, match="no phase has the closed contacts|keeps changing its mode"):
        run(db=0.01, steps=2)
    w = walkers.telescopic_biped(pinned_feet=True)
    q0, _ = walkers.telescopic_impact_posture(w, 0.02, ALPHA)
    ctrl = walkers.telescopic_biped_controller(w, delta_b=0.02, alpha=ALPHA, k_ankle=20.0, swing_guard=0.4)
    res = flexdyn.simulate(w.model, q0, walkers.rigid_rotation_velocity(w, q0, 1.2), np.linspace(0, 8, 8001),
                           controller=ctrl, method="cvode", rtol=1e-10, atol=1e-11)
    g = gait.gait(w.model, res)
    assert len(g.steps) >= 8 and all(s.period > 0.4 and s.length > 0 for s in g.steps)
    assert all("bilateral: released as" in e.cause for e in res.events if e.kind == "lift_off")


def test_a_zeno_ball_stops_with_a_named_error_at_its_accumulation_time():
    """A ball bouncing with e = 0.5 and no rest speed (contact_rest_speed = 0) bounces infinitely
    often before T1 (1 + e) / (1 - e) (T1 = sqrt(2 h / g)): the run stops there with a
    SimulationError naming the contact within a second instead of crawling through the bounces."""
    import re
    import time

    m = flexdyn.Model()
    j = m.add_joint(0, "prismatic", [0, 0, 1], name="z")
    m.append_body(j, 1.0, [0, 0, 0], np.eye(3) * 1e-3)
    m.add_frame("ball", j)
    m.gravity = np.array([0, 0, -9.81])
    cm = flexdyn.ContactModel(m)
    e, h = 0.5, 1.0
    cm.add_contact("bottom", "ball", normal=[0, 0, 1], restitution=e)
    start = time.time()
    with pytest.raises(flexdyn.SimulationError, match="'bottom' keeps changing its mode") as err:
        flexdyn.simulate(cm, [h], [0.0], np.linspace(0, 2, 201), method="cvode", rtol=1e-10, atol=1e-12,
                         contact_rest_speed=0.0)
    assert time.time() - start < 5
    t_stop = float(re.search(r"at t = ([0-9.e+-]+) s", str(err.value)).group(1))
    assert t_stop == pytest.approx(np.sqrt(2 * h / 9.81) * (1 + e) / (1 - e), rel=1e-4)


def test_a_runner_thrown_at_a_wall_never_pulls_on_it():
    """A dual-mass runner thrown at a wall under output following (a controller whose inputs depend
    on the contacts it is told are closed): every mode is settled with the inputs of that mode, so
    the foot leaves the wall the instant the controller would pull on it, and no recorded normal
    force is negative. It then lands on its side on the ground, where neither sticking (the cone
    is left) nor sliding either way (its friction would drive it backwards) is consistent with the
    controller's push: a SimulationError naming the contact, not a silent slide that gains energy
    from its friction (settled with the inputs of the modes before, it used to chatter there)."""
    w = walkers.dual_mass()
    B = walkers.DualMass
    C = np.zeros((2, 5))
    C[0, B.LEG] = C[1, B.WAIST] = 1.0
    P = flexdyn.PointToPointTrajectory
    th0, l0 = np.radians(-60.0), 0.75

    def controller():
        # the leg force and the waist torque; the sole's moment (input 2) is 0: a point foot
        phases = [flexdyn.OutputPhase("wall", ["wall"], C, flexdyn.StackedTrajectory([P([l0], [0.95], 0.2), P([-th0], [-th0 - 1.5], 0.2)]),
                                      inputs=[0, 1]),
                  flexdyn.OutputPhase("flight", [], C, flexdyn.StackedTrajectory([P([0.95], [0.55], 0.25), P([-th0 - 1.5], [-2.2], 0.25)]),
                                      inputs=[0, 1]),
                  flexdyn.OutputPhase("landing", ["ground"], C, flexdyn.StackedTrajectory([P([0.55], [0.9], 0.3), P([-2.2], [0.0], 0.3)]),
                                      inputs=[0, 1])]
        return flexdyn.OutputFollowingController(w.model, w.S, phases, np.full(3, 400.0), np.full(3, 40.0))

    q0 = np.array([1.0 + l0 * np.sin(th0), 0.5 + l0 * np.cos(th0), th0, l0, -th0])
    v0 = np.array([3.0, 2.0, 0.0, 0.0, 0.0])
    assert np.allclose(w.foot(q0), [1.0, 0.5])
    res = flexdyn.simulate(w.model, q0, v0, np.linspace(0, 0.85, 851), controller=controller(), method="cvode", rtol=1e-8,
                           atol=1e-9)
    assert np.asarray(res.normal_force).min() >= 0.0
    lifts = [e for e in res.events if e.kind == "lift_off"]
    assert lifts and all("< 0: lifts off" in e.cause or "reached zero" in e.cause for e in lifts)
    first = res.events[:2]  # the controller's push after the landing would pull: it leaves at once
    assert [e.kind for e in first] == ["touchdown", "lift_off"] and first[1].t == first[0].t == 0.0
    with pytest.raises(flexdyn.SimulationError, match="'ground'.*no mode is consistent"):
        flexdyn.simulate(w.model, q0, v0, np.linspace(0, 1.5, 1501), controller=controller(), method="cvode", rtol=1e-8,
                         atol=1e-9)


def test_bad_controller_and_lock_input_is_named():
    w = walkers.telescopic_biped()
    with pytest.raises(flexdyn.ArgumentError, match="no joint named 'knee'"):
        w.model.lock_at_impact("knee")
    C, spring = w.stance_outputs(1)
    d = flexdyn.PointToPointTrajectory([0.0], [1.0], 1.0)
    with pytest.raises(flexdyn.ArgumentError, match="phase 'p'.*desired trajectory must have 3 entries"):
        flexdyn.OutputFollowingController(w.model, w.S, [flexdyn.OutputPhase("p", ["foot1"], C, d)], kp=np.ones(3),
                                          kd=np.ones(3))
    with pytest.raises(flexdyn.ArgumentError, match="kp"):
        flexdyn.OutputFollowingController(w.model, w.S, [flexdyn.OutputPhase("p", ["foot1"], C, d)], kp=[1.0, 2.0],
                                          kd=np.ones(3))
    ctrl = walkers.telescopic_biped_controller(w)
    ctrl.set_modes(w.model, 0.0, {"foot1": "stick"})
    assert ctrl.phase == "leg1_stance"
    ctrl.set_modes(w.model, 0.1, {"foot2": "stick"})
    assert ctrl.phase == "leg2_stance" and ctrl.phase_start == 0.1
    ctrl.set_modes(w.model, 0.2, {})
    assert ctrl.phase == ""
