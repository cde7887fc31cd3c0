"""flexdyn.viz: the poses drawn (the deformation magnified exactly as documented), the exported
page (self-contained), looked at as a person would: opened in headless Chromium, screenshots at
two animation times show the robot drawn and moved; URDF meshes of a real robot are loaded."""
import os
import shutil
import subprocess

import numpy as np
import pytest

import flexdyn
from flexdyn.experiments import _common as C

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def test_magnified_is_the_rigid_pose_at_0_the_deformed_at_1_and_linear_in_position():
    from flexdyn.viz import magnified

    a, b = np.eye(4), np.eye(4)
    c, s = np.cos(0.01), np.sin(0.01)
    b[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    b[:3, 3] = [1e-3, 0, 2e-3]
    assert np.allclose(magnified(a, b, 0), a) and np.allclose(magnified(a, b, 1), b)
    m = magnified(a, b, 100)
    assert np.allclose(m[:3, 3], [0.1, 0, 0.2]) and np.isclose(np.arctan2(m[1, 0], m[0, 0]), 1.0)


def test_the_poses_drawn(meshcat):
    from flexdyn.viz import Viewer

    cm, sm = C.seed_arm("8.2")
    q_rigid = np.array([0.1, -0.6, 1.2, 0.2, 0.5, 0.3])
    x = flexdyn.static_deflection(sm, q_rigid).q  # sagging under gravity
    q, _ = flexdyn.small_to_exact_state(sm, x, np.zeros(sm.nx))
    view = Viewer(sm, deformation_scale=1)
    aug = cm.augmented
    data = aug.create_data()
    flexdyn.forward_kinematics(aug, data, q)
    for i, X in enumerate(view.joint_poses(x), start=1):  # scale 1: the deformed links
        assert np.allclose(X, data.oMi[cm.link_joint[i]], atol=1e-9)
    rigid = cm.rigid
    rdata = rigid.create_data()
    flexdyn.forward_kinematics(rigid, rdata, flexdyn.sensed_configuration(cm, q))
    for i, X in enumerate(view.joint_poses(x, deformation_scale=0), start=1):  # 0: the rigid arm
        assert np.allclose(X, rdata.oMi[i], atol=1e-12)
    sag = np.linalg.norm(view.tool_position(view.joint_poses(x)) - view.tool_position(view.joint_poses(x, 0)))
    sag100 = np.linalg.norm(view.tool_position(view.joint_poses(x, 100)) - view.tool_position(view.joint_poses(x, 0)))
    assert 1e-4 < sag < 1e-2 and sag100 == pytest.approx(100 * sag, rel=0.05)
    flexdyn.forward_kinematics(rigid, rdata, q_rigid)
    assert all(np.allclose(X, rdata.oMi[i + 1]) for i, X in enumerate(Viewer(rigid).joint_poses(q_rigid)))
    with pytest.raises(ValueError, match="tool_frame 'gripper' is not a frame of seed_elbow_6dof .*tool"):
        Viewer(rigid, tool_frame="gripper")
    with pytest.raises(TypeError, match="model must be a flexdyn.Model"):
        Viewer("robot.urdf")


def seed_motion():
    _, sm = C.seed_arm("8.2")
    traj = flexdyn.PointToPointTrajectory(np.zeros(6), np.full(6, 0.8), 1.0, "second_degree")
    pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(sm, np.zeros(6)).q
    return sm, flexdyn.simulate(sm, x0, np.zeros(sm.nx), np.linspace(0, 1.0, 101), pd)


def screenshot(page, t, out):
    profile = out.parent / f"profile_{t}"
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
           "--use-angle=swiftshader", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}", "--window-size=800,600",
           "--virtual-time-budget=4000", f"--screenshot={out}", f"file://{page}#t={t}"]
    subprocess.run(cmd, capture_output=True, timeout=120, check=True)
    import matplotlib.image

    return matplotlib.image.imread(out)[:, :, :3]


def robot_pixels(img):
    """Pixels of the robot's orange joints and blue links (the background is a blue-grey gradient:
    the links are told from it by their saturation)."""
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    orange = (r > 0.55) & (g < 0.6) & (b < 0.35)
    return orange


def test_the_exported_animation_opens_in_a_browser_shows_the_robot_and_moves(meshcat, tmp_path):
    if CHROMIUM is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("chromium is not installed, and CI must look at the viewer (scripts/install-deps.sh)")
        pytest.skip("chromium is not installed")
    from flexdyn.viz import Viewer

    sm, res = seed_motion()
    view = Viewer(sm, deformation_scale=100)
    view.animate(res, speed=0.5)
    page = view.save_html(tmp_path / "motion.html")
    text = page.read_text()
    assert "<script src" not in text and "http://" not in text.split("<script>")[0]  # nothing to fetch
    start, end = screenshot(page, 0.0, tmp_path / "t0.png"), screenshot(page, 1.0, tmp_path / "t1.png")
    drawn0, drawn1 = robot_pixels(start), robot_pixels(end)
    assert drawn0.sum() > 200 and drawn1.sum() > 200, "the robot is not drawn"
    moved = (drawn0 ^ drawn1).sum()
    assert moved > 0.3 * min(drawn0.sum(), drawn1.sum()), "the robot did not move between t = 0 and t = 1 s"
    assert np.abs(start - end).mean() > 1e-3


def test_urdf_meshes_of_a_real_robot(meshcat, robots):
    from flexdyn.viz import Viewer

    path = robots / "ur_description/urdf/ur5_robot.urdf"
    model = flexdyn.load_urdf(path)
    view = Viewer(model, urdf=path, package_dirs=[robots.parent])
    meshes = [c for c in view.commands if type(c).__name__ == "SetObject"]
    assert len(meshes) >= 7 and not view.skipped
    view.display(flexdyn.neutral(model))
    assert view.html().count("handle_command_bytearray") >= 1


def test_a_missing_mesh_is_named_and_simple_geometry_drawn_instead(meshcat, tmp_path):
    from flexdyn.viz import Viewer

    text = (flexdyn.models_dir() / "planar_2r.urdf").read_text()
    text = text.replace("</link>", '<visual><geometry><mesh filename="package://nowhere/link.stl"/></geometry>'
                                   "</visual></link>", 1)
    broken = tmp_path / "broken.urdf"
    broken.write_text(text)
    view = Viewer(flexdyn.load_urdf(broken), urdf=broken)
    assert any("package://nowhere/link.stl" in s and "not found" in s for s in view.skipped)
    assert sum(type(c).__name__ == "SetObject" for c in view.commands) > 3


def test_a_contact_models_normal_forces_are_arrows_of_their_length(meshcat):
    from flexdyn import walkers
    from flexdyn.experiments.rimless_wheel import PARAMETERS, simulate_wheel
    from flexdyn.viz import Viewer

    w = walkers.rimless_wheel(**PARAMETERS)
    res, strikes = simulate_wheel(w, 0.7 * walkers.rimless_wheel_limit_cycle(w)["omega_after_impact"], 1.0)
    view = Viewer(w.model)
    assert view.tool_frame is None  # no "tool" frame: no tool path
    anim = view.animate(res, fps=20)
    forces = res.normal_force
    arrows = {str(p.lower()): clip for p, clip in anim.clips.items() if "_forces" in p.lower()}
    assert len(arrows) == len(w.model.names)
    k = 0
    clip = arrows[f"/meshcat/robot_forces/{w.model.names[k]}"]
    lengths = np.array([v[1] for v in clip.tracks["scale"].values])
    frames = np.array(clip.tracks["scale"].frames)
    rows = [min(int(np.searchsorted(res.t, f / 20 - 1e-12)), len(res.t) - 1) for f in frames]
    assert np.allclose(lengths, np.maximum(view.force_scale * forces[rows, k], 1e-6))
    assert lengths.max() > 0.05  # the spoke that carries the wheel gets a visible arrow
    assert view.force_scale * np.abs(forces).max() == pytest.approx(0.3 * 1.0)  # 0.3 of the 1 m spokes


def test_closed_link_and_rigid_loop_models_are_drawn_where_they_are(meshcat):
    from flexdyn.viz import Viewer

    g = flexdyn.load_closed_link_urdf(flexdyn.models_dir() / "seed_closed_link_3dof.urdf")
    loop = flexdyn.RigidLoopModel(g)
    data = loop.create_data()
    q_tree = flexdyn.assemble(loop, data, flexdyn.neutral(loop.tree)).q
    q0, v0 = flexdyn.pack_closed_link_state(g, flexdyn.undeformed_closed_link_state(loop, data, q_tree))
    res = flexdyn.simulate(g, q0, v0, np.linspace(0, 0.05, 11))  # sagging under gravity, motors off
    view = Viewer(g)
    assert view.tool_frame == "end_effector"
    view.animate(res)
    state = flexdyn.unpack_closed_link_state(g, res.q[-1], res.v[-1])
    poses = view.joint_poses(res.q[-1])
    for i, X in enumerate(poses, start=1):
        assert np.allclose(X[:3, :3], state.R[i]) and np.allclose(X[:3, 3], state.r[i])
    assert np.allclose(view.tool_position(poses), flexdyn.closed_link_frame_placement(g, state, "end_effector")[:3, 3])
    assert "seed" in view.html() or len(view.html()) > 100_000
    tree_view = Viewer(loop)
    assert len(tree_view.joint_poses(q_tree)) == loop.tree.njoints - 1
