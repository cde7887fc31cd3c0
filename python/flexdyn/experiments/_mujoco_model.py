"""A compliant arm as a MuJoCo user would build it (benchmark and test reference only; flexdyn never
needs MuJoCo at run time).

Every gear-driven compliant revolute joint i of a fixed-base serial CompliantModel becomes

- the link body at the joint placement, carrying six joints applied in order: three slides (x, y, z
  of the joint frame) with the translational stiffness and damping, and three hinges about x, y
  (the tilt part of K_r, B_r) and the joint axis z (no spring: its angle is the link's axial angle,
  the motor-side angle plus the gear twist);
- the rotor, a body of its own on the parent at the same placement, with a hinge about z, the
  rotor's 3x3 inertia as its body inertia (MuJoCo refuses a zero mass: 1e-9 kg) and the rotor
  damping; a motor actuator on that hinge carries the rotor torque u;
- the gear spring, a fixed tendon (axial hinge: 1, rotor hinge: -1/N) with the axial stiffness and
  damping, and the backlash as the tendon's spring dead band.

The link's orientation is Rx(a) Ry(b) Rz(c) (sequential hinges) where flexdyn's exact model uses the
rotation vector: the two agree to second order in the deformation (docs/benchmarks.md states by how
much the motion differs).
"""
import numpy as np

import flexdyn

ROTOR_MASS = 1e-9  # kg: MuJoCo needs a positive body mass; the rotor's mass is carried by its link


def _fmt(v):
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def _quat_wxyz(R):
    """Unit quaternion (w, x, y, z) of the rotation matrix R."""
    w = np.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def _euler_xyz(R):
    """Angles (a, b, c) with R = Rx(a) Ry(b) Rz(c)."""
    b = np.arcsin(np.clip(R[0, 2], -1.0, 1.0))
    a = np.arctan2(-R[1, 2], R[2, 2])
    c = np.arctan2(-R[0, 1], R[0, 0])
    return a, b, c


def _quat_matrix(qx, qy, qz, qw):
    x, y, z, w = np.array([qx, qy, qz, qw]) / np.linalg.norm([qx, qy, qz, qw])
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _diagonal(K, what, joint):
    K = np.asarray(K, dtype=float)
    if np.abs(K - np.diag(np.diag(K))).max() > 1e-12 * max(1.0, np.abs(K).max()):
        raise ValueError(f"compliant_arm_mjcf: joint '{joint}': {what} is not diagonal; MuJoCo's joint springs are "
                         "per axis")
    return np.diag(K)


def _check(cm):
    rigid = cm.rigid
    names = _names(rigid)
    types = list(rigid.joint_types)  # per joint without the universe, as joint_axes
    for i in range(1, rigid.njoints):
        name = names[i]
        if types[i - 1] != "revolute":
            raise ValueError(f"compliant_arm_mjcf: joint '{name}' is {types[i - 1]}; only revolute joints are mapped")
        if name not in cm.compliant_joints:
            raise ValueError(f"compliant_arm_mjcf: joint '{name}' is rigid; every joint must be compliant")
        p = cm.params(name)
        if str(p.drive).lower().split(".")[-1] != "gear":
            raise ValueError(f"compliant_arm_mjcf: joint '{name}' is not gear-driven (drive {p.drive})")
        axis = np.asarray(rigid.joint_axes[i - 1])
        if np.abs(np.asarray(axis, dtype=float) - [0, 0, 1]).max() > 1e-12:
            raise ValueError(f"compliant_arm_mjcf: joint '{name}' turns about {axis}; only +z axes are mapped")


def _names(rigid):
    """Joint names indexed by joint (0: the universe)."""
    return ["universe"] + list(rigid.joint_names)


def _placements(rigid):
    """Joint placements (4x4, in the parent's joint frame) at q = 0, and the world placements."""
    data = rigid.create_data()
    flexdyn.forward_kinematics(rigid, data, np.zeros(rigid.nq))
    world = [np.asarray(X) for X in data.oMi]
    local = [np.eye(4)] + [np.linalg.solve(world[rigid.parents[i]], world[i]) for i in range(1, rigid.njoints)]
    return local, world, data


def compliant_arm_mjcf(cm, qpos0=None, tool_frame="tool", timestep=1e-3, integrator="RK4"):
    """The MJCF (a string) of the fixed-base serial CompliantModel cm, with a keyframe "start" at
    qpos0 if given (mujoco_qpos of an exact configuration); raises ValueError naming the joint for
    what it cannot map (rigid, direct-drive or prismatic joints, axes other than +z, non-diagonal
    stiffness)."""
    _check(cm)
    rigid = cm.rigid
    names = _names(rigid)
    local, world, data = _placements(rigid)
    children = {i: [c for c in range(1, rigid.njoints) if rigid.parents[c] == i] for i in range(rigid.njoints)}
    tool_joint = None
    if tool_frame is not None:
        fid = rigid.frame_id(tool_frame)
        tool_joint = int(rigid.frame_parents[fid])
        tool_in_joint = np.linalg.solve(world[tool_joint], np.asarray(flexdyn.frame_placement(rigid, data, tool_frame)))

    def body(i, indent):
        name = names[i]
        p = cm.params(name)
        X = local[i]
        kt, bt = _diagonal(p.K_t, "K_t", name), _diagonal(p.B_t, "B_t", name)
        kr, br = _diagonal(p.K_r, "K_r", name), _diagonal(p.B_r, "B_r", name)
        M = np.asarray(rigid.body_inertia(i))
        m, c = rigid.body_mass(i), np.asarray(rigid.body_com(i))
        Ic = M[3:, 3:] - m * (c @ c * np.eye(3) - np.outer(c, c))
        Ir = np.asarray(p.rotor_inertia, dtype=float)
        pad = " " * indent
        pose = f'pos="{_fmt(X[:3, 3])}" quat="{_fmt(_quat_wxyz(X[:3, :3]))}"'
        full = lambda I: _fmt([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])  # noqa: E731
        lines = [
            f'{pad}<body name="rotor_{name}" {pose}>',
            f'{pad}  <inertial pos="0 0 0" mass="{ROTOR_MASS:g}" fullinertia="{full(Ir)}"/>',
            f'{pad}  <joint name="theta_{name}" type="hinge" axis="0 0 1" damping="{p.rotor_damping:.17g}"/>',
            f'{pad}</body>',
            f'{pad}<body name="{name}_link" {pose}>',
            f'{pad}  <inertial pos="{_fmt(c)}" mass="{m:.17g}" fullinertia="{full(Ic)}"/>',
        ]
        for k, ax in enumerate(("1 0 0", "0 1 0", "0 0 1")):
            lines.append(f'{pad}  <joint name="d{"xyz"[k]}_{name}" type="slide" axis="{ax}" '
                         f'stiffness="{kt[k]:.17g}" damping="{bt[k]:.17g}"/>')
        for k, ax in enumerate(("1 0 0", "0 1 0")):
            lines.append(f'{pad}  <joint name="r{"xy"[k]}_{name}" type="hinge" axis="{ax}" '
                         f'stiffness="{kr[k]:.17g}" damping="{br[k]:.17g}"/>')
        lines.append(f'{pad}  <joint name="axial_{name}" type="hinge" axis="0 0 1"/>')
        if i == tool_joint:
            lines.append(f'{pad}  <site name="{tool_frame}" pos="{_fmt(tool_in_joint[:3, 3])}"/>')
        for ch in children[i]:
            lines += body(ch, indent + 2)
        lines.append(f"{pad}</body>")
        return lines

    g = np.asarray(rigid.gravity)[:3]
    out = [f'<mujoco model="{rigid.name if hasattr(rigid, "name") else "flexdyn_arm"}">',
           f'  <option timestep="{timestep:g}" integrator="{integrator}" gravity="{_fmt(g)}">',
           '    <flag contact="disable"/>', "  </option>", "  <worldbody>"]
    for ch in children[0]:
        out += body(ch, 4)
    out += ["  </worldbody>", "  <tendon>"]
    for i in range(1, rigid.njoints):
        name = names[i]
        p = cm.params(name)
        gap = float(p.backlash)
        out.append(f'    <fixed name="gear_{name}" stiffness="{float(np.asarray(p.K_r)[2, 2]):.17g}" '
                   f'damping="{float(np.asarray(p.B_r)[2, 2]):.17g}" springlength="{-gap:.17g} {gap:.17g}">')
        out.append(f'      <joint joint="axial_{name}" coef="1"/>')
        out.append(f'      <joint joint="theta_{name}" coef="{-1.0 / p.gear_ratio:.17g}"/>')
        out.append("    </fixed>")
    out += ["  </tendon>", "  <actuator>"]
    for i in range(1, rigid.njoints):
        out.append(f'    <motor name="u_{names[i]}" joint="theta_{names[i]}" gear="1"/>')  # u: the rotor torque
    out.append("  </actuator>")
    if qpos0 is not None:
        out += ["  <keyframe>", f'    <key name="start" qpos="{_fmt(qpos0)}"/>', "  </keyframe>"]
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


def mujoco_qpos(cm, q_aug):
    """MuJoCo's qpos (per joint: rotor angle, slides x y z, hinges x y z) of the exact compliant
    model's augmented configuration q_aug (the link pose relative to its joint frame, the rotor
    angle), in the joint order of compliant_arm_mjcf."""
    iq = [None] + list(cm.augmented.idx_q)  # indexed by augmented joint (0: the universe)
    out = []
    for i in range(1, cm.rigid.njoints):
        k = iq[cm.link_joint[i]]
        x, y, z, qx, qy, qz, qw = q_aug[k:k + 7]
        a, b, c = _euler_xyz(_quat_matrix(qx, qy, qz, qw))
        theta = q_aug[iq[cm.rotor_joint[i]]]
        out.append((i, [theta], [x, y, z, a, b, c]))
    # MuJoCo numbers joints depth first in document order: rotor of i, then link i and its subtree
    order = []

    def walk(i):
        for ch in [c for c in range(1, cm.rigid.njoints) if cm.rigid.parents[c] == i]:
            order.extend(out[ch - 1][1])
            order.extend(out[ch - 1][2])
            walk(ch)
    walk(0)
    return np.array(order)
