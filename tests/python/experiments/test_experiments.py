"""The experiment scripts run end to end (short --quick runs) and write their plots and summary."""
import json
import math
import os
import pathlib
import subprocess
import sys

import pytest

EXPERIMENTS = ["seed_ch7", "seed_ch8", "seed_ch9", "work_precision", "manipulability", "parallel_arms", "rimless_wheel", "contact_convergence",
               "telescopic_biped", "compliant_landing", "telescopic_rimless_wheel", "talos_wall", "wall_flip", "talos_flip", "wiper",
               "calibration", "tolerance_monte_carlo"]


def mujoco_bench():
    """The MuJoCo runner of the work-precision study beside the extension module (the Release build
    makes it when the mujoco wheel is installed, which CI does), or None."""
    import flexdyn

    path = pathlib.Path(flexdyn._core.__file__).parents[2] / "bench" / "flexdyn_bench_mujoco"
    if path.exists():
        return path
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return None
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"the mujoco wheel is installed but {path} was not built")
    return None


def rimless_wheel_reference(m, l, n, slope, inertia, g):
    """The rimless wheel's steady gait by iterating its return map to the fixed point: a stance
    conserves energy (the hub rises and falls as an inverted pendulum about the foot, leg from
    slope - alpha to slope + alpha off the vertical), a heel strike conserves the angular
    momentum about the new foot; the step period by the trapezoidal rule on t = int dpsi / omega(psi)
    after the substitution psi = centre + half sin(u), which removes nothing singular but checks the
    quadrature with another rule."""
    import numpy as np

    a = np.pi / n
    J = inertia + m * l * l
    om_plus = 1.0
    for _ in range(2000):
        om_minus = np.sqrt(om_plus ** 2 + 2 * m * g * l * (np.cos(slope - a) - np.cos(slope + a)) / J)
        # L about the new foot before: I w + m l^2 w cos(2 alpha) (the hub moves normal to the old leg)
        om_plus = (inertia * om_minus + m * l * l * om_minus * np.cos(2 * a)) / J
    centre, half = slope, a
    u = np.linspace(-np.pi / 2, np.pi / 2, 200001)
    psi = centre + half * np.sin(u)
    rate = np.sqrt(om_plus ** 2 + 2 * m * g * l * (np.cos(slope - a) - np.cos(psi)) / J)
    f = half * np.cos(u) / rate
    period = float(np.sum((f[1:] + f[:-1]) * np.diff(u)) / 2)
    return {"omega_after_impact": om_plus, "step_period": period}


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_writes_plots_and_summary(name, tmp_path):
    if name.startswith("talos"):
        from flexdyn.reference_data import example_robot_data_dir
        if example_robot_data_dir() is None:
            if os.environ.get("CI", "").lower() == "true":
                pytest.fail("CI installs example-robot-data, but it is missing")
            pytest.skip(f"{name} needs the example-robot-data wheel")
    extra = []
    if name == "work_precision" and mujoco_bench():
        extra = ["--mujoco-bench", str(mujoco_bench())]
    res = subprocess.run([sys.executable, "-m", f"flexdyn.experiments.{name}", "--out", str(tmp_path), "--quick"] + extra,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
    assert [str(p) for p in pngs] == sorted(summary["plots"])
    assert str(tmp_path / "summary.json") in res.stdout
    if name == "seed_ch8":
        # the deformation the sensors cannot see is millimetres, not zero and not metres
        assert 0.1 < summary["max_unseen_deformation_error_mm"] < 50
        # the exact model tracks like the small one: micrometres apart on millimetres of error
        ex = summary["exact_model"]
        assert ex["max_tool_difference_exact_minus_small_um"] < 0.01 * 1e3 * ex["max_actual_error_mm"]
        assert abs(ex["max_actual_error_mm"] - summary["max_actual_error_mm"]) < 0.01 * summary["max_actual_error_mm"]
    if name == "seed_ch9":
        # the servo lag dominates the error (millimetres); the deformation the motor sensors
        # miss is a fraction of a millimetre; the two Table 9.5 arms differ by a few N m at most
        assert 1 < summary["max_actual_error_mm"] < 100
        assert 0.01 < summary["max_unseen_error_mm"] < 5
        assert summary["max_unseen_error_mm"] < summary["max_actual_error_mm"]
        assert 0 < max(summary["max_torque_difference_soft_minus_stiff_Nm"]) < 50
    if name == "rimless_wheel":
        # the steady gait is the closed-form limit cycle, derived here independently of flexdyn.walkers
        p = summary["parameters"]
        ref = rimless_wheel_reference(p["mass"], p["leg_length"], p["spokes"], p["slope"], p["hub_inertia"], p["gravity"])
        assert abs(summary["omega_after_impact"] / ref["omega_after_impact"] - 1) < 1e-6
        assert abs(summary["step_period"] / ref["step_period"] - 1) < 1e-6
        assert summary["steps"] >= 40
    if name == "telescopic_biped":
        # seed 002 §4.3: 1.31 m/s at db = 0.05 m (two decimals); the strike in the designed posture
        # (eq 44, here by the law of cosines); unilateral feet walk the same gait there
        st = summary["steady_db_0.05_k_0"]
        assert st["steady"] and abs(st["walking_speed"] - 1.31) < 0.005
        l1, l2, a = 0.95, 1.05, summary["parameters"]["table_1"]["alpha"]
        assert abs(st["step_length"] / math.sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * math.cos(a)) - 1) < 1e-6
        assert abs(summary["steady_db_0.05_k_0_unilateral_feet"]["walking_speed"] / st["walking_speed"] - 1) < 1e-6
        rows = summary["sweep"]["0.0"]
        assert sum(r["steady"] for r in rows) >= 3
        # the speed grows with db (the asymmetry restores more energy per step)
        v = [r["walking_speed"] for r in rows if r["steady"]]
        assert all(b > a for a, b in zip(v, v[1:]))
    if name == "talos_wall":
        # the statics at the end of the push: the wall's push is balanced by the soles' friction, the
        # weight by the soles and the hands' friction; the hands leave the wall after the push
        st = summary["statics_end_of_push"]
        assert st["wall_push_N"] > 0.05 * summary["body_weight_N"]
        assert abs(st["soles_friction_x_N"] / st["wall_push_N"] - 1) < 0.01
        assert abs(st["vertical_support_over_weight"] - 1) < 1e-3
        assert len(summary["hand_lift_off_times_after_push"]) == 2
        assert all(1.3 < t < 2.0 for t in summary["hand_lift_off_times_after_push"])
    if name == "talos_flip":
        # Talos' attempt: one touch of the wall, its impulse the change of momentum, in flight the angular
        # momentum about the centre of mass kept and the centre falling at g; it does not turn over
        # (the figures that say why are reported, their sense bounded here)
        f = summary["flight"]
        assert summary["wall_touchdowns"] == 1 and 0.05 < summary["lift_off"] < 0.3
        assert summary["stance_impulse_relative_error"] < 1e-3
        assert f["angular_momentum_relative_drift"] < 1e-4 and abs(f["centre_of_mass_vertical_acceleration"] / -9.81 - 1) < 1e-5
        assert f["angular_momentum_y"] < 0  # backwards, away from the wall
        land = summary["landing"]
        assert land is not None and -360 < land["turn_deg"] < -90
        assert summary["torque_peak_over_limit_wall"] > 1 and not summary["centre_of_pressure_on_sole"]
        assert len(summary["missing"]) >= 4
        # with Talos' effort limits the joints saturate and the trunk goes forward, not over
        lim = summary["with_effort_limits"]
        assert lim["fraction_of_samples_a_leg_or_torso_joint_at_its_limit"] > 0.5
        assert lim["pelvis_pitch_range_deg"][1] > summary["pelvis_pitch_touchdown_deg"] + 10
        assert lim["pelvis_pitch_range_deg"][0] > -90
    if name == "wiper":
        # seed 001 ch. 4: PI holds the least worn rubber and not the others, state feedback all three;
        # in time the PI loop chatters more on worse rubber, the state feedback on the EKF's estimates less
        sg = summary["chatter"]["small_gain_by_C2"]["0.22"]
        assert sg["rubber 1, PI"]["passes"] and not sg["rubber 2, PI"]["passes"] and not sg["rubber 3, PI"]["passes"]
        assert all(sg[f"rubber {k}, state feedback"]["passes"] for k in (1, 2, 3))
        assert all(15 < v["peak_frequency_Hz"] < 30 for v in sg.values())  # the arm mode, the seed's ~22 Hz
        sims = summary["chatter"]["simulations"]
        pi = [sims[f"rubber {k}, no noise"]["PI_chatter_rms_rad_s"] for k in (1, 2, 3)]
        assert pi[0] < pi[1] < pi[2]
        assert all(sims[k]["state_feedback_chatter_rms_rad_s"] < 0.5 * sims[k]["PI_chatter_rms_rad_s"]
                   for k in sims if k.startswith("rubber 3"))
        # ch. 5: feed-forward cuts the error after the reversals, the integral sign reversal cuts it further
        r = summary["friction_compensation"]["results"]
        assert 0 < r["PI+FF"]["error_reduction_vs_PI_percent"] < r["PI(Irev)+FF"]["error_reduction_vs_PI_percent"]
        assert r["PI(Irev)+FF"]["reversals"] >= 3
        # ch. 3: the surfaces fit their design; the joint optimum draws less current than the overrun-only one
        d = summary["trajectory_design"]
        assert max(d["leave_one_out_error_of_range"].values()) < 0.1
        assert all(d["optima_checked"][s]["current_reduction_percent"] >= 0 for s in ("top", "bottom"))
    if name == "tolerance_monte_carlo":
        # every case runs; the tolerances move the tool off the nominal path, by less than the PD lag
        # that the nominal arm itself has against its desired path
        assert summary["cases"] == 6 and summary["failed"] == 0
        assert 0 < summary["max_deviation_mm"]["mean"] <= summary["max_deviation_mm"]["max"]
        assert summary["max_deviation_mm"]["max"] < summary["nominal"]["max_error_mm"]
        assert len(summary["worst_cases"]) == 5
        assert all(0.8 <= w[f"k{j}"] <= 1.2 and 0 <= w[f"b{j}"] <= 5e-4 for w in summary["worst_cases"]
                   for j in range(1, 7))
    if name == "calibration":
        # seed 004: the RR arm recovers Table 3.3; on the Meca500 (sagging ~1 mm under gravity, 10 um
        # noise) identifying stiffness with the geometry brings the held-out error to the noise, below
        # the geometric fit, the learned residual and robot_cal_tools' 1.5 mm, on robot A and on B
        assert summary["rr"]["max_error_of_recovered_errors"] < 1e-9 and summary["rr"]["rank"] == 8
        for robot in ("A", "B"):
            m = summary["meca500"][robot]
            e = m["errors"]
            assert m["sag_mm"]["max_position_mm"] > 0.3
            assert e["nominal"]["mean_position_mm"] > 10
            assert e["compliance-aware"]["max_position_mm"] < 0.1 < e["geometric"]["max_position_mm"]
            assert e["compliance-aware"]["max_position_mm"] < 0.5 * min(v["max_position_mm"] for k, v in e.items()
                                                                        if k != "compliance-aware")
            assert e["compliance-aware"]["max_position_mm"] < summary["anchors"]["robot_cal_tools_mm"]
            k2 = m["compliance_aware"]["stiffness"]["k_axis[2]"]
            truth = summary["meca500"]["stiffness_axial_N_m_per_rad"][robot]
            assert k2["identifiable"] and abs(k2["estimate"] - truth) < 5 * k2["standard_error"] + 0.02 * truth
            assert not m["compliance_aware"]["stiffness"]["k_axis[1]"]["identifiable"]  # vertical: never loaded
        assert summary["alpha4"]["jacobian_rank_seed_table"] == 6 and summary["alpha4"]["jacobian_rank_spec_section_5"] == 5
        assert summary["alpha4"]["seven_row_equals_six_row_m"] < 1e-14
    if name == "wall_flip":
        # one touch of the wall, its impulse the change of momentum; in flight the angular momentum about
        # the centre of mass is kept and the centre falls at g (the summary's own checks, bounded here)
        ch, f = summary["checks"], summary["flip"]
        assert f["wall_touchdowns"] == 1 and f["landing"] is not None
        assert ch["angular_momentum_relative_drift"] < 1e-6 and ch["impulse_relative_error"] < 2e-3
        assert abs(ch["centre_of_mass_vertical_acceleration"] / -9.81 - 1) < 1e-6
        assert f["wall_force_peak_bw"] < summary["parameters"]["seed"]["wall_force_peak_max_bw"]
    if name == "telescopic_rimless_wheel":
        # the steady gait lands in the designed posture (law of cosines, recomputed here) and its legs put in
        # what the strike takes out; more extension walks faster
        st = summary["steady_s_1.15_T_0.50"]
        assert st["steady"]
        l1, l2, a = 1.0, 1.15, 2 * math.pi / summary["parameters"]["chosen"]["spokes"]
        assert abs(st["step_length"] / math.sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * math.cos(a)) - 1) < 1e-7
        assert abs(st["input_work_over_strike_loss"] - 1) < 1e-4
        rows = [r for r in summary["sweep"]["0.50"] if r["outcome"] in ("walks", "settling")]
        assert len(rows) >= 2
        v = [r["walking_speed"] for r in rows]
        assert all(b > a for a, b in zip(v, v[1:]))
    if name == "compliant_landing":
        # the compliant legs' impact is the shank's alone (its closed form), smaller than the rigid leg's;
        # the stiffer the joints, the larger the force and gear-torque peaks, and all end standing
        rigid = summary["runs"]["rigid"]
        soft = [r for k, r in summary["runs"].items() if k != "rigid"]
        for r in soft:
            assert abs(r["normal_impulse"] / r["normal_impulse_closed_form"] - 1) < 1e-8
            assert abs(r["impact_energy_loss"] / r["impact_energy_loss_closed_form"] - 1) < 1e-8
            assert r["normal_impulse"] < 0.5 * rigid["normal_impulse"]
            assert abs(r["final_ground_force"] / rigid["final_ground_force"] - 1) < 0.05
        peaks = [r["peak_ground_force_after_touchdown"] for r in soft]
        assert all(b > a for a, b in zip(peaks, peaks[1:])) and peaks[0] > rigid["peak_ground_force_after_touchdown"]
        assert soft[-1]["max_trunk_height_difference_to_rigid"] < soft[0]["max_trunk_height_difference_to_rigid"]
    if name == "contact_convergence":
        # the compliant motion approaches the rigid one as the stiffness grows, and carries the same weight
        diffs = [r["max_position_difference_m"] for r in summary["compliant"].values()]
        assert all(b < 0.7 * a for a, b in zip(diffs, diffs[1:])), diffs
        for r in summary["compliant"].values():
            assert abs(r["final_normal_force_N"] / (9.81 * math.cos(summary["parameters"]["theta"])) - 1) < 1e-2
    if name == "manipulability":
        six = summary["six_dof"]
        assert six["min_singular_at_it"] < 0.05  # the sweep passes close to the singularity
        assert six["E_s_damped_max"] > 0.1       # and the damped E_s sees it
    if name == "parallel_arms":
        r = summary["redundant_3dof"]
        # the optimiser reaches the maximum that sampling the self-motion finds (kinematic measure)
        k = r["kinematic_optimum"]
        assert k["measure"] >= r["start_measure"]
        assert abs(k["measure"] - k["sampled_max_on_branch"]) < 1e-3 * k["measure"]
        assert k["projected_gradient"] < 1e-6
    if name == "work_precision":
        (seed,) = summary["problems"]  # --quick: the seed arm only
        rk4 = [r for r in seed["runs"] if r["family"] == "rk4"]
        # the bisection ends at a step that runs and one that does not (1.5 ms is unstable on the arm)
        assert any("failed" in r for r in rk4) and any("error_m" in r for r in rk4)
        assert 5e-4 < seed["rk4_largest_step_reaching_target_s"] < 1.6e-3
        assert min(r["error_m"] for r in rk4 if "error_m" in r) < 1e-9  # RK4 at a stable step is essentially exact
        auto = [r for r in seed["runs"] if r["family"] == "auto" and "error_m" in r]
        assert auto and all(r["ran"] for r in auto)
        if extra:  # the MuJoCo peer: the same arm, converging, and slower than flexdyn to 1e-6 m
            mj = summary["mujoco"]
            assert mj["motion_difference_to_exact_m"] < 1e-6  # 1e-7 m measured over 0.3 s
            assert mj["motion_difference_to_small_deformation_m"] > 10 * mj["motion_difference_to_exact_m"]
            rk4 = {r["step_s"]: r["error_m"] for r in mj["runs"] if r["family"] == "mujoco rk4"}
            assert rk4[5e-4] < rk4[1e-3] / 8  # fourth order (16x per halving; the reference's floor aside)
            first = {r["step_s"]: r["error_m"] for r in mj["runs"] if r["family"] == "mujoco implicitfast"}
            assert 5 < first[1e-3] / first[1e-4] < 20  # first order
            assert mj["speedup_vs_fastest_mujoco"] > 1


def test_talos_flip_centroidal_momentum_is_pinocchios():
    """talos_flip.centroidal (the base rows of M v, the centre of mass from M's block) against
    Pinocchio's computeCentroidalMomentum at a random state of Talos."""
    pin = pytest.importorskip("pinocchio")
    import numpy as np
    from flexdyn.reference_data import example_robot_data_dir
    if example_robot_data_dir() is None:
        pytest.skip("needs the example-robot-data wheel")
    from flexdyn.experiments import talos_flip
    m, q = talos_flip.talos()
    rng = np.random.default_rng(3)
    q = q.copy()
    q[3:7] = rng.normal(size=4)
    q[3:7] /= np.linalg.norm(q[3:7])
    q[7:] += 0.2 * rng.normal(size=m.nq - 7)
    v = rng.normal(size=m.nv)
    c, p, L = talos_flip.centroidal(m, q, v)
    urdf = example_robot_data_dir() / "talos_data/robots/talos_full_v2.urdf"
    pm = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    assert [pm.names[j] for j in range(2, pm.njoints)] == list(m.joint_names[1:pm.njoints - 1])
    pd = pm.createData()
    pin.computeCentroidalMomentum(pm, pd, q, v)
    assert np.allclose(c, pd.com[0], atol=1e-10)
    assert np.allclose(p, pd.hg.linear, atol=1e-9)
    assert np.allclose(L, pd.hg.angular, atol=1e-9)
