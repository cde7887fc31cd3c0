"""Seed 004 (Meca500 calibration): the RR two-link identification of Tables 3.1-3.5, then the
Meca500 of Tables 4.1-4.6 measured with joint compliance under gravity and noise, calibrated four
ways (nominal, geometric, compliance-aware, geometric + the seed's learned residual) and
transferred from robot A to the softer robot B.

    python -m flexdyn.experiments.calibration --out out/calibration [--quick]

Writes rr_iterations.png, meca500_errors.png, meca500_error_cdf.png, meca500_stiffness.png,
residual_network_training.png and summary.json (every parameter and figure below).
"""
import time

import numpy as np

from flexdyn import calibration as cal

from . import _common as C

MM = 1e-3
HALF_PI = np.pi / 2

# --- RR (seed Tables 3.1-3.5) ------------------------------------------------------------------
RR_NOMINAL = [(0.0, 0.0, 170 * MM, HALF_PI), (HALF_PI, 180 * MM, 0.0, 0.0)]
RR_ERRORS = [(0.001, 0.16 * MM, 0.17 * MM, 0.002), (0.005, 0.12 * MM, 0.14 * MM, 0.017)]  # Table 3.3
SEED_TABLE_3_4 = {1: (0.000942, 0.1608, 0.1696, 0.002), 10: (0.000971, 0.1609, 0.1691, 0.002),
                  100: (0.001, 0.16, 0.17, 0.002)}  # link 1: dtheta (rad), dd (mm), da (mm), dalpha (rad)

# --- Meca500 (seed Tables 4.1-4.6) --------------------------------------------------------------
MECA_NOMINAL = [(-HALF_PI, 135 * MM, 0, -HALF_PI), (0, 0, 135 * MM, 0), (0, 0, 38 * MM, -HALF_PI), (0, 120 * MM, 0, 0),
                (0, 0, 0, HALF_PI), (0, 0, 0, -HALF_PI), (np.pi, 70 * MM, 0, 0)]
MECA_ACTUAL = [(-1.5708, 137 * MM, 0, -1.5708), (-0.1, 0, 136.4 * MM, -0.06), (-0.15, 0, 40.3 * MM, -1.5668),
               (0.06, 120.35 * MM, 0, -0.004), (-0.15, 0.16 * MM, 0, 1.5708), (0, -0.027 * MM, 0, -1.5708),
               (3.1416, 70 * MM, 0, 0)]
FIXED_ROW = 4  # row 4 has no joint (Table 4.2 prints its theta as the constant 0.06)
JOINT_RANGES_DEG = [(-175, 175), (-70, 90), (-135, 70), (-170, 170), (-115, 115), (-36000, 36000)]  # Table 4.4
GRID_DEG = [(-175, 175), (-60, 60), (-120, 60), (-160, 160), (-90, 90), (0, 0)]  # Table 4.5
GRID_POINTS = {"A": (10, 10, 10, 10, 10, 1), "B": (5, 5, 5, 6, 5, 1)}
# link masses (kg) and centres of mass (m, each row's DH frame): our estimate of a 4.5 kg arm
MASSES = [1.0, 0.8, 0.6, 0.4, 0.3, 0.2, 0.05]
COMS = [(0, 0, 0.03), (-0.0675, 0, 0), (-0.019, 0, 0), (0, 0, -0.06), (0, 0.01, 0), (0, 0, 0.005), (0, 0, -0.01)]
PAYLOAD_KG, PAYLOAD_COM = 0.5, (0, 0, 0.03)
# Table 4.6 gives 2 and 1 N m/rad for robots A and B; with a real arm's masses that stiffness would
# fold the arm under its own weight (about 2.6 rad at joint 2), so the seed's Simscape bodies must
# have been far lighter. A static deflection depends only on load / stiffness: we keep the seed's
# A:B ratio and scale by 1000, which sags the tool by about 1 mm, the size of the seed's RR residual.
STIFFNESS = {"A": 2000.0, "B": 1000.0}
TILT_OVER_AXIAL = 5.0
NOISE_POSITION_M, NOISE_ORIENTATION_RAD = 10e-6, 50e-6  # a laser tracker with a 6-DoF probe
ROBOT_CAL_TOOLS_MM = 1.5  # robot_cal_tools' published simulation accuracy (issue 18's anchor)


def rr_study(quick, rng):
    """Table 3.4/3.5: the recovered link errors by iteration, position and orientation measured."""
    nominal = cal.DHRobot(RR_NOMINAL)
    actual = cal.DHRobot([tuple(n + e for n, e in zip(r, err)) for r, err in zip(RR_NOMINAL, RR_ERRORS)])
    Q = rng.uniform(-np.pi, np.pi, (20 if quick else 50, 2))
    names = [f"{w}[{i}]" for i in (1, 2) for w in ("theta_offset", "d", "a", "alpha")]
    res = cal.calibrate(nominal, Q, actual.poses(Q), parameters=names)
    p0 = nominal.parameters
    index = [nominal.parameter_names.index(n) for n in names]
    rows = []
    for it in res.iterations:
        err = (it["parameters"] - p0)[index]
        err[[1, 2, 5, 6]] /= MM
        rows.append({"iteration": it["iteration"], "link1": err[:4].tolist(), "link2": err[4:].tolist(),
                     "rms_position_m": it["rms_position"]})
    truth = np.array([v for e in RR_ERRORS for v in e])
    truth[[1, 2, 5, 6]] /= MM
    final = np.array(rows[-1]["link1"] + rows[-1]["link2"])
    return {"poses": len(Q), "measured": "positions and orientations", "parameters": names,
            "true_errors": {"link1": truth[:4].tolist(), "link2": truth[4:].tolist()},
            "iterations": rows, "seed_table_3_4_link1": SEED_TABLE_3_4,
            "max_error_of_recovered_errors": float(np.abs(final - truth).max()),
            "rank": res.identifiability["rank"], "unidentifiable": res.identifiability["unidentifiable"],
            "converged": res.converged, "message": res.message}


def meca500(rows):
    return cal.DHRobot(rows, fixed_rows=[FIXED_ROW])


def compliance(stiffness):
    return cal.DHCompliance(MASSES, np.array(COMS), axial_stiffness=np.full(6, stiffness),
                            tilt_stiffness=np.full(6, TILT_OVER_AXIAL * stiffness), payload_mass=PAYLOAD_KG,
                            payload_com=PAYLOAD_COM)


def grid(points):
    axes = [np.radians(np.linspace(lo, hi, n)) for (lo, hi), n in zip(GRID_DEG, points)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 6)  # seed eq 4.1 (ndgrid)


def uniform_poses(K, rng):
    lo, hi = np.radians([g[0] for g in GRID_DEG]), np.radians([g[1] for g in GRID_DEG])
    return lo + (hi - lo) * rng.random((K, 6))


def measure(T, rng):
    """Noisy pose measurements: N(0, sigma) on each position axis and each rotation-vector axis."""
    T = T.copy()
    T[:, :3, 3] += rng.normal(0, NOISE_POSITION_M, (len(T), 3))
    for k in range(len(T)):
        w = rng.normal(0, NOISE_ORIENTATION_RAD, 3)
        a = np.linalg.norm(w)
        K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / a
        T[k, :3, :3] = T[k, :3, :3] @ (np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K)
    return T


def rotation_log(R):
    """Rotation vectors of a stack of rotation matrices (angles below pi)."""
    c = np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)
    a = np.arccos(c)
    v = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], -1)
    s = np.where(a > 1e-12, a / (2 * np.sin(np.maximum(a, 1e-12))), 0.5)
    return v * s[:, None]


def pose_error(P, T):
    """6-vectors (position m, orientation rad) taking predictions P to measurements T, K x 6."""
    return np.hstack([T[:, :3, 3] - P[:, :3, 3], rotation_log(np.einsum("kji,kjl->kil", P[:, :3, :3], T[:, :3, :3]))])


def stats(e):
    p, o = np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)
    return {"mean_position_mm": float(p.mean() / MM), "max_position_mm": float(p.max() / MM),
            "mean_orientation_mrad": float(o.mean() * 1e3), "max_orientation_mrad": float(o.max() * 1e3)}


def geometric_parameters(robot):
    names = [f"{w}[{i}]" for i in range(1, robot.nrows + 1) for w in ("theta_offset", "d", "a", "alpha")]
    return names + ["beta[2]", "tool.x", "tool.y", "tool.z", "tool.rx", "tool.ry", "tool.rz"]


def stiffness_parameters():
    return [f"k_{w}[{j}]" for w in ("axis", "tilt") for j in range(1, 7)]


def fit_network(q, e, quick, seed, start=None, loss="mae", epochs=None):
    """The seed's 128-64-32 ReLU network from joint angles to the 6-vector pose error (80/20 split
    for validation); start: a trained network to fine-tune (transfer)."""
    net = start.copy() if start is not None else cal.ResidualNetwork(6, 6, seed=seed)
    order = np.random.default_rng(seed).permutation(len(q))
    cut = int(0.8 * len(q))
    tr, va = order[:cut], order[cut:]
    h = net.fit(q[tr], e[tr], epochs=epochs or (15 if quick else 50), batch_size=128, learning_rate=1e-3,
                loss=loss, validation=(q[va], e[va]), progress=False)
    return net, h


def meca_robot_study(label, nominal, actual, comp_true, cal_set, train_set, test_q, rng, quick, prog,
                     network_a=None):
    """Calibrates robot `label` from measured poses at cal_set and reports errors on test_q."""
    out = {"stiffness_N_m_per_rad": {"axial": comp_true.axial_stiffness.tolist(),
                                     "tilt": comp_true.tilt_stiffness.tolist()}}
    truth_test = measure(cal.deflected_poses(actual, comp_true, test_q), rng)
    Y = measure(cal.deflected_poses(actual, comp_true, cal_set), rng)
    out["calibration_poses"], out["test_poses"] = len(cal_set), len(test_q)
    errors = {"nominal": pose_error(nominal.poses(test_q), truth_test)}
    out["sag_mm"] = stats(pose_error(actual.poses(test_q), cal.deflected_poses(actual, comp_true, test_q)))
    prog.step(f"{label}: geometric")
    t = time.perf_counter()
    geo = cal.calibrate(nominal, cal_set, Y, parameters=geometric_parameters(nominal), orientation_weight=0.2)
    out["geometric"] = {"iterations": len(geo.iterations) - 1, "wall_s": time.perf_counter() - t,
                        "rank": geo.identifiability["rank"], "parameters": len(geo.parameter_names),
                        "unidentifiable": geo.identifiability["unidentifiable"]}
    errors["geometric"] = pose_error(geo.robot.poses(test_q), truth_test)
    prog.step(f"{label}: compliance-aware")
    t = time.perf_counter()
    guess = compliance(1500.0)  # the same starting guess for both robots
    phys = cal.calibrate(nominal, cal_set, Y, parameters=geometric_parameters(nominal) + stiffness_parameters(),
                         compliance=guess, orientation_weight=0.2)
    out["compliance_aware"] = {"iterations": len(phys.iterations) - 1, "wall_s": time.perf_counter() - t,
                               "rank": phys.identifiability["rank"], "parameters": len(phys.parameter_names),
                               "unidentifiable": phys.identifiability["unidentifiable"], "message": phys.message}
    names = list(phys.parameter_names)
    out["compliance_aware"]["stiffness"] = {
        n: {"estimate": float(phys.estimates[names.index(n)]), "standard_error": float(phys.standard_errors[names.index(n)]),
            "identifiable": n not in phys.identifiability["unidentifiable"]} for n in stiffness_parameters()}
    errors["compliance-aware"] = pose_error(cal.deflected_poses(phys.robot, phys.compliance, test_q), truth_test)
    # the learned residual on top of the geometric calibration (the seed's method)
    prog.step(f"{label}: residual network")
    Yt = measure(cal.deflected_poses(actual, comp_true, train_set), rng)
    target = pose_error(geo.robot.poses(train_set), Yt)
    t = time.perf_counter()
    if network_a is None:
        net, hist = fit_network(train_set, target, quick, seed=1)
        histories = {"A": hist}
    else:  # Model B: A's network fine-tuned on B's few samples (Huber, the seed's choice); Model C: B only
        net, hist_b = fit_network(train_set, target, quick, seed=2, start=network_a, loss="huber")
        net_c, hist_c = fit_network(train_set, target, quick, seed=3)
        errors["geometric + network trained on B only (Model C)"] = errors["geometric"] - net_c.predict(test_q)
        histories = {"B (fine-tuned from A)": hist_b, "C (B only)": hist_c}
    key = "geometric + network" if network_a is None else "geometric + network transferred from A (Model B)"
    errors[key] = errors["geometric"] - net.predict(test_q)
    out["network"] = {"layers": [6, 128, 64, 32, 6], "parameters": net.n_parameters, "training_poses": len(train_set),
                      "wall_s": time.perf_counter() - t, "loss": "mae" if network_a is None else "huber (fine-tune)"}
    out["errors"] = {k: stats(e) for k, e in errors.items()}
    return out, errors, geo, phys, net, histories


def meca_study(quick, rng, prog):
    nominal, actual = meca500(MECA_NOMINAL), meca500(MECA_ACTUAL)
    test_q = uniform_poses(300 if quick else 2000, rng)
    comp = {k: compliance(v) for k, v in STIFFNESS.items()}
    grid_a, grid_b = grid(GRID_POINTS["A"]), grid(GRID_POINTS["B"])
    # A: calibration poses and the network's training set drawn from its 10^5-pose grid
    pick_a = rng.permutation(len(grid_a))
    n_cal, n_train = (150, 1500) if quick else (500, 10000)
    a, err_a, geo_a, phys_a, net_a, hist_a = meca_robot_study(
        "A", nominal, actual, comp["A"], grid_a[pick_a[:n_cal]], grid_a[pick_a[n_cal:n_cal + n_train]], test_q, rng,
        quick, prog)
    # B: a few samples of its 3,750-pose grid, for both its calibration and the transfer
    pick_b = rng.permutation(len(grid_b))[: 120 if quick else 390]
    b, err_b, geo_b, phys_b, net_b, hist_b = meca_robot_study(
        "B", nominal, actual, comp["B"], grid_b[pick_b], grid_b[pick_b], test_q, rng, quick, prog, network_a=net_a)
    grid_sizes = {k: int(np.prod(v)) for k, v in GRID_POINTS.items()}
    return {"A": a, "B": b, "grid_poses": grid_sizes}, {"A": err_a, "B": err_b}, {"A": phys_a, "B": phys_b}, \
        {**{f"A: {k}": v for k, v in hist_a.items()}, **{f"B: {k}": v for k, v in hist_b.items()}}


def alpha4_check():
    """Seed Table 4.1's alpha_4 = 0: row 4 is a fixed 120 mm offset along the forearm (joint 4's
    axis), so the wrist's twists sit on rows 5 and 6 and joints 4-6 intersect; the 7-row table is the
    6-row one with (q4, 120, 0, pi/2). SPEC section 5 moves theta4-theta6 onto rows 4-6, which makes
    joints 4 and 5 coaxial: its position-and-orientation Jacobian loses rank."""
    def rank(robot, q):
        h, J = 1e-6, []
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = h
            a, b = robot.pose(q + dq), robot.pose(q - dq)
            w = rotation_log((a[:3, :3] @ b[:3, :3].T)[None])[0]
            J.append(np.r_[(a[:3, 3] - b[:3, 3]) / (2 * h), w / (2 * h)])
        return int(np.linalg.matrix_rank(np.array(J).T, tol=1e-8))
    q = np.array([0.3, 0.4, -0.5, 0.6, 0.7, 0.2])
    seed7 = meca500(MECA_NOMINAL)
    six = cal.DHRobot([MECA_NOMINAL[0], MECA_NOMINAL[1], MECA_NOMINAL[2], (0, 120 * MM, 0, HALF_PI), MECA_NOMINAL[5],
                       MECA_NOMINAL[6]])
    spec = cal.DHRobot([MECA_NOMINAL[0], MECA_NOMINAL[1], MECA_NOMINAL[2], (0, 120 * MM, 0, 0), (0, 0, 0, HALF_PI),
                        (0, 0, 0, -HALF_PI)], tool=np.array([[-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, 70 * MM], [0, 0, 0, 1.0]]))
    wrist_centre = seed7.poses(np.zeros((1, 6)))[0][:3, 3]
    return {"seven_row_equals_six_row_m": float(np.abs(seed7.pose(q) - six.pose(q)).max()),
            "jacobian_rank_seed_table": rank(seed7, q), "jacobian_rank_spec_section_5": rank(spec, q),
            "flange_at_q0_mm": (wrist_centre / MM).tolist(),
            "used": "the seed's 7-row table with row 4 fixed (alpha_4 = 0 is right: a pure 120 mm offset)"}


def plots(out, written, rr, meca, errors, phys, histories):
    plt = C.pyplot()
    # RR: recovered errors by iteration against the truth and the seed's Table 3.4
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    labels = ["dtheta (rad)", "dd (mm)", "da (mm)", "dalpha (rad)"]
    for ax, link in zip(axes, ("link1", "link2")):
        it = [r["iteration"] for r in rr["iterations"]]
        vals = np.array([r[link] for r in rr["iterations"]])
        truth = np.array(rr["true_errors"][link])
        for k in range(4):
            ax.semilogy(it, np.abs(vals[:, k] - truth[k]) / abs(truth[k]) + 1e-16, "o-", label=labels[k])
        if link == "link1":
            for n, seed_row in SEED_TABLE_3_4.items():
                ax.semilogy([n] * 4, np.abs(np.array(seed_row) - truth) / np.abs(truth) + 1e-16, "kx")
        ax.set_xscale("symlog", linthresh=1)
        ax.set_xlabel("iteration")
        ax.set_ylabel("relative error of the recovered error")
        ax.set_title(f"RR {link} (x: seed Table 3.4)" if link == "link1" else f"RR {link}")
        ax.legend(fontsize=8)
    C.save(fig, out, "rr_iterations.png", written)
    # Meca500: mean and max position error per method, A and B
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    for ax, robot in zip(axes, ("A", "B")):
        st = meca[robot]["errors"]
        names = list(st)
        x = np.arange(len(names))
        ax.bar(x - 0.2, [st[n]["mean_position_mm"] for n in names], 0.4, label="mean")
        ax.bar(x + 0.2, [st[n]["max_position_mm"] for n in names], 0.4, label="max")
        ax.axhline(ROBOT_CAL_TOOLS_MM, color="k", ls="--", lw=1, label="robot_cal_tools (1.5 mm)")
        ax.set_yscale("log")
        ax.set_xticks(x)
        short = {"geometric + network": "geometric\n+ network",
                 "geometric + network trained on B only (Model C)": "geometric + network\non B only (Model C)",
                 "geometric + network transferred from A (Model B)": "geometric + network\nfrom A (Model B)"}
        ax.set_xticklabels([short.get(n, n) for n in names], fontsize=7)
        ax.set_ylabel("held-out position error (mm)")
        ax.set_title(f"Meca500 {robot} (k = {STIFFNESS[robot]:.0f} N m/rad)")
        ax.legend(fontsize=8)
    C.save(fig, out, "meca500_errors.png", written)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    for ax, robot in zip(axes, ("A", "B")):
        for name, e in errors[robot].items():
            p = np.sort(np.linalg.norm(e[:, :3], axis=1)) / MM
            ax.semilogx(p, np.linspace(0, 1, len(p)), label=name)
        ax.set_xlabel("held-out position error (mm)")
        ax.set_ylabel("fraction of poses")
        ax.set_title(f"Meca500 {robot}")
        ax.legend(fontsize=7)
    C.save(fig, out, "meca500_error_cdf.png", written)
    fig, ax = plt.subplots(figsize=(8, 4))
    for shift, robot in ((-0.15, "A"), (0.15, "B")):
        s = meca[robot]["compliance_aware"]["stiffness"]
        names = [n for n in stiffness_parameters() if s[n]["identifiable"]]
        x = np.array([stiffness_parameters().index(n) for n in names]) + shift
        truth = np.array([STIFFNESS[robot] * (1 if "axis" in n else TILT_OVER_AXIAL) for n in names])
        est = np.array([s[n]["estimate"] for n in names])
        ax.errorbar(x, est / truth, yerr=2 * np.array([s[n]["standard_error"] for n in names]) / truth, fmt="o",
                    capsize=3, label=f"robot {robot} (2 sigma)")
    ax.axhline(1, color="k", lw=0.8)
    ax.set_xticks(range(12))
    ax.set_xticklabels(stiffness_parameters(), rotation=45, fontsize=8)
    ax.set_ylabel("identified / true stiffness")
    ax.set_title("compliance-aware calibration: identified joint stiffness (unidentifiable ones omitted)")
    ax.legend(fontsize=8)
    C.save(fig, out, "meca500_stiffness.png", written)
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, h in histories.items():
        ax.semilogy(h.validation, label=name)
    ax.set_xlabel("epoch")
    ax.set_ylabel("validation loss (standardised)")
    ax.set_title("the seed's residual network (128-64-32 ReLU, Adam)")
    ax.legend(fontsize=8)
    C.save(fig, out, "residual_network_training.png", written)


def main():
    args, out = C.parse_args(__doc__, "out/calibration")
    rng = np.random.default_rng(2024)
    prog = C.Progress(1 + 3 + 3, "calibration")
    rr = rr_study(args.quick, rng)
    prog.step("RR done")
    meca, errors, phys, histories = meca_study(args.quick, rng, prog)
    prog.done()
    written = []
    plots(out, written, rr, meca, errors, phys, histories)
    best_a = meca["A"]["errors"]["compliance-aware"]
    summary = {
        "quick": args.quick,
        "rr": rr,
        "meca500": {
            "nominal_dh_m_rad": MECA_NOMINAL, "actual_dh_m_rad": MECA_ACTUAL, "fixed_row": FIXED_ROW,
            "joint_ranges_deg": JOINT_RANGES_DEG, "grid_deg": GRID_DEG, "grid_points": GRID_POINTS,
            "masses_kg": MASSES, "coms_m": COMS, "payload_kg": PAYLOAD_KG,
            "stiffness_axial_N_m_per_rad": STIFFNESS, "tilt_over_axial": TILT_OVER_AXIAL,
            "stiffness_note": "Table 4.6's 2 and 1 N m/rad scaled by 1000 (ratio kept): with a 4.5 kg arm the seed's "
                              "values would fold it; the sag is then about 1 mm, the seed's RR residual size",
            "noise": {"position_m": NOISE_POSITION_M, "orientation_rad": NOISE_ORIENTATION_RAD},
            **meca,
        },
        "alpha4": alpha4_check(),
        "anchors": {"robot_cal_tools_mm": ROBOT_CAL_TOOLS_MM,
                    "compliance_aware_A_max_over_robot_cal_tools": best_a["max_position_mm"] / ROBOT_CAL_TOOLS_MM,
                    "seed_rr_residual_after_network_mm": "0.008-0.03 per axis (Fig. 3.23, labels not attributable)",
                    "seed_meca500_results": "missing from the seed file (it ends at Table 4.6)"},
        "plots": written,
    }
    C.write_summary(out, summary, written)
    for robot in ("A", "B"):
        st = meca[robot]["errors"]
        print(f"Meca500 {robot}: mean / max position error (mm) " +
              "; ".join(f"{k} {v['mean_position_mm']:.4f} / {v['max_position_mm']:.4f}" for k, v in st.items()))
    print(f"RR: recovered Table 3.3 to {rr['max_error_of_recovered_errors']:.1e} in {len(rr['iterations']) - 1} "
          f"iterations")


if __name__ == "__main__":
    main()
