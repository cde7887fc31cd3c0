"""3-D views of robots and simulations on meshcat (pip install 'flexdyn[viz]'): the viewer
Pinocchio and Drake users know, in a browser.

    from flexdyn.viz import Viewer
    view = Viewer(model, deformation_scale=100)   # Model, CompliantModel, SmallDeformationModel, ContactModel
    view.animate(result)                           # a SimulationResult of that model
    view.save_html("motion.html")                  # one file, opens without a server

Each link moves with its joint's frame. With a compliant model the deformation (the link's pose
against the pose the rigid robot takes at the motor-side angles) is magnified by
``deformation_scale``, so that a 1 mm deflection shows as 10 cm at 100. A ContactModel's
animation draws each contact's normal force as an arrow. ``live=True`` (or
``zmq_url=``) also drives a running meshcat server as the scene is built. docs/viz.md.
"""
import numpy as np

import flexdyn

from .._optional import require
from . import html as _html
from . import scene as _scene


def _rotation_log(R):
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    angle = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return w / 2
    return angle / (2 * np.sin(angle)) * w


def _rotation_exp(w):
    angle = np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if angle < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(angle) / angle * K + (1 - np.cos(angle)) / angle**2 * K @ K


def magnified(X_rigid, X_deformed, scale):
    """The pose X_rigid moved towards X_deformed by `scale` times the way (position and rotation)."""
    X = np.eye(4)
    X[:3, :3] = X_rigid[:3, :3] @ _rotation_exp(scale * _rotation_log(X_rigid[:3, :3].T @ X_deformed[:3, :3]))
    X[:3, 3] = X_rigid[:3, 3] + scale * (X_deformed[:3, 3] - X_rigid[:3, 3])
    return X


class Viewer:
    """A meshcat scene of one robot (see the module's documentation)."""

    def __init__(self, model, *, deformation_scale=1.0, urdf=None, package_dirs=(), tool_frame=None, name="robot",
                 live=False, zmq_url=None):
        self._g = require("meshcat.geometry", "flexdyn.viz")
        self._c = require("meshcat.commands", "flexdyn.viz")
        self._path = require("meshcat.path", "flexdyn.viz")
        self.deformation_scale = float(deformation_scale)
        self.contact = None
        if isinstance(model, flexdyn.ContactModel):  # its robot, plus its contacts' force arrows
            self.contact = model
            model = model.compliance if model.compliance is not None else model.robot
        if isinstance(model, flexdyn.RigidLoopModel):  # its spanning tree (q of a rigid loop is the tree's)
            model = model.tree
        self.graph = None
        if isinstance(model, flexdyn.ClosedLinkModel):
            self.kind, self.small, self.compliant, self.graph = "closed", None, None, model
        elif isinstance(model, flexdyn.SmallDeformationModel):
            self.kind, self.small, self.compliant = "small", model, model.compliant
        elif isinstance(model, flexdyn.CompliantModel):
            self.kind, self.small, self.compliant = "compliant", None, model
        elif isinstance(model, flexdyn.Model):
            self.kind, self.small, self.compliant = "rigid", None, None
        else:
            raise TypeError("Viewer: model must be a flexdyn.Model, CompliantModel, SmallDeformationModel, "
                            "ContactModel, ClosedLinkModel or RigidLoopModel, got "
                            f"{type(model).__name__}")
        self.model = model
        self.rigid = None if self.graph is not None else (self.compliant.rigid if self.compliant is not None else model)
        self._rdata = self.rigid.create_data() if self.rigid is not None else None
        if self.compliant is not None:
            self._aug = self.compliant.augmented
            self._adata = self._aug.create_data()
            self._link_joint = list(self.compliant.link_joint)
        self.name = name
        self.commands = []
        self.skipped = []
        self._vis = None
        if live or zmq_url:
            meshcat = require("meshcat", "flexdyn.viz")
            self._vis = meshcat.Visualizer(zmq_url=zmq_url)
        self._t0, self._speed, self._label = 0.0, 1.0, ""
        self._build(urdf, package_dirs, tool_frame)

    # ---- the scene -----------------------------------------------------------------------------
    def _node(self, *parts):
        return self._path.Path(("meshcat", self.name) + tuple(str(p) for p in parts))

    def _send(self, cmd):
        self.commands.append(cmd)
        if self._vis is not None:
            self._vis.window.send(cmd)

    def _build(self, urdf, package_dirs, tool_frame):
        if self.graph is not None:
            return self._build_closed_links(tool_frame)
        self._nodes = [f"joint_{i}" for i in range(1, self.rigid.njoints)]
        compliant = set(self.compliant.compliant_joints) if self.compliant is not None else set()
        if urdf is not None:
            parts, self.skipped = _scene.urdf_visuals(self.rigid, str(urdf), package_dirs)
            if not any(parts.values()):
                parts = _scene.link_geometry(self.rigid, compliant)
        else:
            parts = _scene.link_geometry(self.rigid, compliant)
        placements = _scene.neutral_placements(self.rigid)
        L = _scene.characteristic_length(self.rigid, placements)
        if self.contact is not None:
            L = max(L, self._contact_geometry(parts))
        self._place(parts, "joint", L)
        names = self.rigid.frame_names
        self.tool_frame = self._tool_frame(tool_frame, names, "tool" if "tool" in names else None)
        self._tool = names.index(self.tool_frame) if self.tool_frame is not None else 0
        oMi, oMf = placements
        self._tool_joint = self.rigid.frame_parents[self._tool]
        self._tool_offset = np.linalg.solve(oMi[self._tool_joint], oMf[self._tool])
        self.display(self._neutral_state())

    def _contact_geometry(self, parts):
        """A spoke from each contact's frame to its point and a ball there; returns the largest reach
        from a joint (the scene's size when the links themselves are points, a rimless wheel)."""
        oMi, oMf = _scene.neutral_placements(self.rigid)
        reach = 0.0
        for name in self.contact.names:
            c = self.contact.contact(name)
            f = self.rigid.frame_names.index(c["frame"])
            j = self.rigid.frame_parents[f]
            offset = np.linalg.solve(oMi[j], oMf[f])
            a, b = offset[:3, 3], (offset @ np.append(np.asarray(c["point"], float), 1.0))[:3]
            reach = max(reach, float(np.linalg.norm(b)))
            r = 0.01 * max(reach, 0.1)
            if np.linalg.norm(b - a) > 1e-6:
                T, length = _scene._along_y(a, b)
                parts[j].append((f"contact_{name}_spoke", self._g.Cylinder(length, r),
                                 self._g.MeshLambertMaterial(color=_scene.LINK_COLOR), T))
            T = np.eye(4)
            T[:3, 3] = b
            parts[j].append((f"contact_{name}", self._g.Sphere(2 * r), self._g.MeshLambertMaterial(color=0x20A040), T))
        return reach

    def _place(self, parts, prefix, L):
        """Every part on its node (prefix_<key>/<part>), and the camera at the scene's size L."""
        self._length = L
        for key, items in parts.items():
            for pname, geometry, material, T in items:
                node = self._node(f"{prefix}_{key}", pname)
                self._send(self._c.SetObject(geometry, material, node))
                self._send(self._c.SetTransform(T, node))
        cam = self._path.Path(("Cameras", "default", "rotated", "<object>"))
        self._send(self._c.SetProperty("position", [1.5 * L, 1.1 * L, 1.5 * L], cam))  # y is up in that frame

    def _tool_frame(self, asked, names, default):
        if asked is not None and asked not in names:
            raise ValueError(f"Viewer: tool_frame '{asked}' is not a frame of {self._name()} (frames: {', '.join(names)})")
        return asked if asked is not None else default

    def _build_closed_links(self, tool_frame):
        """A ClosedLinkModel: one node per link, moving with its centre-of-mass frame."""
        parts, L = _scene.closed_link_geometry(self.graph)
        self._nodes = [f"link_{i}" for i in range(1, self.graph.nlinks + 1)]
        self._place(parts, "link", L)
        names = list(self.graph.frame_names)
        self.tool_frame = self._tool_frame(tool_frame, names, names[0] if len(names) == 1 else None)
        if self.tool_frame is not None:
            f = self.graph.frames[names.index(self.tool_frame)]
            self._tool_on_link = (f.link, np.asarray(f.placement))
        try:  # the undeformed arm at its tree's neutral configuration, assembled
            loop = flexdyn.RigidLoopModel(self.graph)
            data = loop.create_data()
            q = flexdyn.assemble(loop, data, flexdyn.neutral(loop.tree)).q
            self.display(flexdyn.pack_closed_link_state(self.graph, flexdyn.undeformed_closed_link_state(loop, data, q))[0])
        except flexdyn.Error:
            pass  # a mechanism that does not assemble at q = 0 is drawn from its first state

    def _neutral_state(self):
        q = flexdyn.neutral(self.rigid)
        if self.kind == "rigid":
            return q
        if self.kind == "small":
            return self.small.undeformed_state(q)
        return self.compliant.undeformed_configuration(q)

    # ---- poses of a state ----------------------------------------------------------------------
    def joint_poses(self, state, deformation_scale=None):
        """World placements (4x4) of the rigid robot's joints 1..n as drawn for `state` (q of the
        model, or x of a SmallDeformationModel), with the deformation magnified."""
        s = self.deformation_scale if deformation_scale is None else float(deformation_scale)
        state = np.asarray(state, float)
        if self.kind == "closed":  # the links as simulated (no rigid reference to magnify against)
            st = flexdyn.unpack_closed_link_state(self.graph, state, np.zeros(self.graph.nv))
            poses = []
            for i in range(1, self.graph.nlinks + 1):
                X = np.eye(4)
                X[:3, :3], X[:3, 3] = st.R[i], st.r[i]
                poses.append(X)
            return poses
        if self.kind == "rigid":
            flexdyn.forward_kinematics(self.rigid, self._rdata, state)
            return [np.array(X) for X in self._rdata.oMi[1:]]
        q = state
        if self.kind == "small":
            q, _ = flexdyn.small_to_exact_state(self.small, state, np.zeros(self.small.nx))
        flexdyn.forward_kinematics(self.rigid, self._rdata, flexdyn.sensed_configuration(self.compliant, q))
        flexdyn.forward_kinematics(self._aug, self._adata, q)
        return [magnified(np.array(self._rdata.oMi[i]), np.array(self._adata.oMi[self._link_joint[i]]), s)
                for i in range(1, self.rigid.njoints)]

    def tool_position(self, poses):
        """The tool frame's drawn position, from the drawn poses (joint_poses)."""
        if self.graph is not None:
            link, placement = self._tool_on_link
            X = poses[link - 1] if link > 0 else np.eye(4)
            return (X @ placement)[:3, 3]
        X = poses[self._tool_joint - 1] if self._tool_joint > 0 else np.eye(4)
        return (X @ self._tool_offset)[:3, 3]

    def display(self, state):
        """Shows the robot at one state."""
        for node, X in zip(self._nodes, self.joint_poses(state)):
            self._send(self._c.SetTransform(X, self._node(node)))

    def animate(self, result, *, speed=1.0, fps=30, tool_path=True, play=True, repetitions=1):
        """Animates a SimulationResult of this viewer's model: `speed` 1 is real time, 0.1 ten
        times slower; the tool frame's path is drawn (with the same magnification), and a
        ContactModel's normal forces as arrows."""
        animation = require("meshcat.animation", "flexdyn.viz")
        t = np.asarray(result.t, float)
        X = np.asarray(result.q, float)
        if X.ndim != 2 or len(X) != len(t) or len(t) < 2:
            raise ValueError("animate: result must be a SimulationResult (t and q with one row per output)")
        if not speed > 0:
            raise ValueError(f"animate: speed must be > 0, got {speed}")
        rows = _frame_rows(t, fps, speed)  # the output shown at each frame of display time
        anim = animation.Animation(default_framerate=fps)
        path = []
        for k, row in enumerate(rows):
            poses = self.joint_poses(X[row])
            if self.tool_frame is not None:
                path.append(self.tool_position(poses))
            with anim.at_frame(_FrameTarget(self._node()), k) as frame:
                for node, P in zip(self._nodes, poses):
                    frame[node].set_transform(P)
        forces = np.asarray(getattr(result, "normal_force", np.zeros((0, 0))), float)
        if self.contact is not None and forces.size:
            self._force_arrows(anim, X, forces, rows)
        if tool_path and self.tool_frame is not None:
            pts = np.array(path).T.astype(np.float32)
            line = self._g.Line(self._g.PointsGeometry(pts), self._g.LineBasicMaterial(color=_scene.TOOL_COLOR))
            self._send(self._c.SetObject(line, path=self._path.Path(("meshcat", self.name + "_tool_path"))))
        self._send(self._c.SetAnimation(anim, play=play, repetitions=repetitions))
        self._t0, self._speed = float(t[0]), float(speed)
        scale = f"deformation x {self.deformation_scale:g}" if self.compliant is not None else \
            ("as simulated" if self.graph is not None else "rigid")
        self._label = f"{self._name()}: {scale}, speed x {speed:g}"
        return anim

    def _force_arrows(self, anim, X, forces, rows):
        """One arrow per contact along its plane's normal from the contact point, its length the
        normal force (force_scale m/N: the largest force is 0.3 of the robot's size)."""
        L = self._length
        largest = float(np.max(np.abs(forces))) if forces.size else 0.0
        self.force_scale = 0.3 * L / largest if largest > 0 else 0.0
        r = 0.012 * L
        for k, name in enumerate(self.contact.names):
            node = self._path.Path(("meshcat", self.name + "_forces", name))
            arrow = self._g.Cylinder(1.0, r)
            T = np.eye(4)
            T[1, 3] = 0.5  # the unit cylinder from the node's origin along its y axis
            self._send(self._c.SetObject(arrow, self._g.MeshLambertMaterial(color=0x20A040), node.append("shaft")))
            self._send(self._c.SetTransform(T, node.append("shaft")))
            normal = np.asarray(self.contact.contact(name)["normal"], float)
            R, _ = _scene._along_y(np.zeros(3), normal / np.linalg.norm(normal))
            for f, row in enumerate(rows):
                P = R.copy()
                P[:3, 3] = flexdyn.contact_position(self.contact, X[row], name)
                length = max(self.force_scale * forces[row, k], 1e-6)
                with anim.at_frame(_FrameTarget(node), f) as frame:
                    frame.set_transform(P)
                    frame.set_property("scale", "vector3", [1.0, length, 1.0])

    # ---- export ----------------------------------------------------------------------------------
    def html(self, title=None):
        """The scene (and its animation) as one self-contained HTML page."""
        require("umsgpack", "flexdyn.viz")
        return _html.page(self.commands, title=title or f"flexdyn: {self._name()}", label=self._label,
                          t0=self._t0, speed=self._speed)

    def save_html(self, path, title=None):
        """Writes html() to `path`; returns the path."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.html(title))
        return path

    def _name(self):
        return self.graph.name if self.graph is not None else self.rigid.name

    def url(self):
        """The live viewer's address (live=True), else None."""
        return self._vis.url() if self._vis is not None else None


def _frame_rows(t, fps, speed):
    """Per animation frame (fps frames per second of display time, `speed` simulated seconds per
    displayed second): the last output at or before its simulated time."""
    frames = max(2, int(round((t[-1] - t[0]) / speed * fps)) + 1)
    tk = t[0] + np.minimum(np.arange(frames) / fps * speed, t[-1] - t[0])
    return np.minimum(np.searchsorted(t, tk - 1e-12), len(t) - 1)


class _FrameTarget:
    """What meshcat's Animation.at_frame needs of a visualizer: its path."""

    def __init__(self, path):
        self.path = path


__all__ = ["Viewer", "magnified"]
