"""Shared helpers of the experiment scripts: arguments, progress bar, the seed arms, tool
positions, plots and the summary file."""
import argparse
import json
import pathlib
import sys
import time

import numpy as np

import flexdyn


def parse_args(description, default_out, extra=None):
    """The experiment's arguments (--out, --quick, and what extra(parser) adds) and its output directory."""
    ap = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=default_out, help="directory for the plots and summary.json")
    ap.add_argument("--quick", action="store_true", help="shorter runs (for tests)")
    if extra is not None:
        extra(ap)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    return args, out


class Progress:
    """A text progress bar on stderr: Progress(total, label); .step(note); .done()."""

    def __init__(self, total, label):
        self.total, self.label, self.k, self.t0 = total, label, 0, time.time()
        self._draw("")

    def _draw(self, note):
        width = 30
        filled = int(width * self.k / max(self.total, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {self.k}/{self.total} {note:<40}")
        sys.stderr.flush()

    def step(self, note=""):
        self.k += 1
        self._draw(note)

    def done(self):
        sys.stderr.write(f"\r{self.label}: done in {time.time() - self.t0:.1f} s{' ' * 60}\n")


def seed_arm(table="8.2", backlash=None, law=None):
    """(CompliantModel, SmallDeformationModel) of the seed's 6-DOF arm, optionally with the same
    backlash (rad) on every joint."""
    name = "seed_elbow_6dof.urdf" if table == "8.2" else "seed_elbow_6dof_table7_2.urdf"
    cm = flexdyn.load_compliant_urdf(flexdyn.models_dir() / name)
    if backlash is not None or law is not None:
        params = {}
        for j in cm.compliant_joints:
            p = cm.params(j)
            if backlash is not None:
                p.backlash = backlash
            if law is not None:
                p.backlash_law = law
            params[j] = p
        cm = flexdyn.CompliantModel(cm.rigid, params)
    return cm, flexdyn.SmallDeformationModel(cm)


def tool_poses(sm, X, frame="tool"):
    """Actual and sensed tool positions (K x 3, m) and orientation errors (K x 3, rad) of the
    small-deformation states in the rows of X (exact kinematics of the deformed arm)."""
    actual, sensed, orient = [], [], []
    zero = np.zeros(sm.nx)
    for x in X:
        q, _ = flexdyn.small_to_exact_state(sm, x, zero)
        e = flexdyn.end_effector_error(sm.compliant, q, frame)
        actual.append(e["actual"][:3, 3])
        sensed.append(e["sensed"][:3, 3])
        orient.append(e["orientation"])
    return np.array(actual), np.array(sensed), np.array(orient)


def desired_tool_positions(sm, trajectory, t, frame="tool"):
    rigid = sm.compliant.rigid
    data = rigid.create_data()
    out = []
    for tk in t:
        flexdyn.forward_kinematics(rigid, data, trajectory(tk)[0])
        out.append(flexdyn.frame_placement(rigid, data, frame)[:3, 3])
    return np.array(out)


def rigid_torques(sm, trajectory, t):
    """Link-side torques of the rigid arm following the trajectory exactly, rotors included
    (RNEA + N^2 Ia q_dd + N^2 b q_dot)."""
    rigid = sm.compliant.rigid
    data = rigid.create_data()
    rows = []
    for tk in t:
        q, qd, qdd = trajectory(tk)
        tau = flexdyn.rnea(rigid, data, q, qd, qdd).copy()
        for i, j in enumerate(sm.compliant.compliant_joints):
            p = sm.compliant.params(j)
            n2 = p.gear_ratio ** 2
            ia = float(np.asarray(p.rotor_inertia)[2, 2])
            tau[i] += n2 * ia * qdd[i] + n2 * p.rotor_damping * qd[i]
        rows.append(tau)
    return np.array(rows)


STATS_FIELDS = ("steps", "rhs_evals", "jacobian_evals", "linear_setups", "error_test_failures",
                "nonlinear_iterations", "nonlinear_convergence_failures", "wall_time")


def stats_dict(stats):
    """The integrator's counters of a SimulationResult (r.stats) as a dict, for summary.json."""
    return {k: getattr(stats, k) for k in STATS_FIELDS}


def gear_ratios(sm):
    return np.array([sm.compliant.params(j).gear_ratio for j in sm.compliant.compliant_joints])


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def wall_and_ground(ax, wall_x):
    """A stick diagram's wall (the plane x = wall_x) and ground, equal axes in metres."""
    ax.axvline(wall_x, color="k", lw=3)
    ax.axhline(0.0, color="k", lw=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")


def save(fig, out, name, written):
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    written.append(str(path))
    pyplot().close(fig)


def write_summary(out, summary, written):
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))
    animations = summary.get("animations", [])
    print(f"wrote {len(written)} plots, " + (f"{len(animations)} animations " if animations else "") + f"and {path}:")
    for w in list(written) + list(animations):
        print(f"  {w}")


def animation(model, result, out, name, written, deformation_scale=100.0, speed=1.0):
    """A self-contained HTML animation of a simulation (flexdyn.viz, deformation magnified) beside
    the plots, its path added to `written` (the summary's "animations"); skipped with a note when
    meshcat (flexdyn[viz]) is not installed."""
    from flexdyn.viz import Viewer

    try:
        view = Viewer(model, deformation_scale=deformation_scale)
    except ImportError as e:
        print(f"(no {name}: {e})")
        return None
    view.animate(result, speed=speed)
    path = out / name
    view.save_html(path)
    written.append(str(path))
    return path


def contour_pair(x, y, panels, xlabel, ylabel, suptitle):
    """A figure of two filled contour maps side by side; panels = [(Z, title), (Z, title)] with
    Z[j, i] the value at (x[i], y[j])."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, (Z, title) in zip(axes, panels):
        cs = ax.contourf(x, y, Z, levels=20, cmap="viridis")
        fig.colorbar(cs, ax=ax)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    fig.suptitle(suptitle)
    return fig


def measure_grid(x, y, configuration, measures):
    """Maps for contour_pair: Z[k][j, i] = measures[k](configuration(x[i], y[j]))."""
    Z = [np.zeros((len(y), len(x))) for _ in measures]
    for i, xi in enumerate(x):
        for j, yj in enumerate(y):
            q = configuration(xi, yj)
            for Zk, f in zip(Z, measures):
                Zk[j, i] = f(q)
    return Z


def plot_ellipse(ax, center, e, scale, *style, **kw):
    """The planar ellipse of a measure's result e (axes, directions), scaled and centred."""
    t = np.linspace(0, 2 * np.pi, 100)
    pts = np.asarray(e["directions"]) @ np.vstack([e["axes"][0] * np.cos(t), e["axes"][1] * np.sin(t)])
    ax.plot(center[0] + scale * pts[0], center[1] + scale * pts[1], *style, **kw)
