"""3-D views of robots and simulations on meshcat (pip install 'flexdyn[viz]'): the viewer
Pinocchio and Drake users know, in a browser.

    from flexdyn.viz import Viewer
    view = Viewer(model, deformation_scale=100)   # Model, CompliantModel or SmallDeformationModel
    view.animate(result)                           # a SimulationResult of that model
    view.save_html("motion.html")                  # one file, opens without a server

Each link moves with its joint's frame. With a compliant model the deformation (the link's pose
against the pose the rigid robot takes at the motor-side angles) is magnified by
``deformation_scale``, so that a 1 mm deflection shows as 10 cm at 100. ``live=True`` (or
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

    def __init__(self, model, *, deformation_scale=1.0, urdf=None, package_dirs=(), name="robot", live=False,
                 zmq_url=None):
        self._g = require("meshcat.geometry", "flexdyn.viz")
        self._c = require("meshcat.commands", "flexdyn.viz")
        self._path = require("meshcat.path", "flexdyn.viz")
        self.deformation_scale = float(deformation_scale)
        if isinstance(model, flexdyn.SmallDeformationModel):
            self.kind, self.small, self.compliant = "small", model, model.compliant
        elif isinstance(model, flexdyn.CompliantModel):
            self.kind, self.small, self.compliant = "compliant", None, model
        elif isinstance(model, flexdyn.Model):
            self.kind, self.small, self.compliant = "rigid", None, None
        else:
            raise TypeError("Viewer: model must be a flexdyn.Model, CompliantModel or SmallDeformationModel, got "
                            f"{type(model).__name__}")
        self.model = model
        self.rigid = self.compliant.rigid if self.compliant is not None else model
        self._rdata = self.rigid.create_data()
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
        self._build(urdf, package_dirs)

    # ---- the scene -----------------------------------------------------------------------------
    def _node(self, *parts):
        return self._path.Path(("meshcat", self.name) + tuple(str(p) for p in parts))

    def _send(self, cmd):
        self.commands.append(cmd)
        if self._vis is not None:
            self._vis.window.send(cmd)

    def _build(self, urdf, package_dirs):
        compliant = set(self.compliant.compliant_joints) if self.compliant is not None else set()
        if urdf is not None:
            parts, self.skipped = _scene.urdf_visuals(self.rigid, str(urdf), package_dirs)
            if not any(parts.values()):
                parts = _scene.link_geometry(self.rigid, compliant)
        else:
            parts = _scene.link_geometry(self.rigid, compliant)
        for j, items in parts.items():
            for pname, geometry, material, T in items:
                self._send(self._c.SetObject(geometry, material, self._node(f"joint_{j}", pname)))
                self._send(self._c.SetTransform(T, self._node(f"joint_{j}", pname)))
        L = _scene.characteristic_length(self.rigid)
        cam = self._path.Path(("Cameras", "default", "rotated", "<object>"))
        self._send(self._c.SetProperty("position", [1.5 * L, 1.1 * L, 1.5 * L], cam))  # y is up in that frame
        tool = [f for f, n in enumerate(self.rigid.frame_names) if n == "tool"]
        self._tool = tool[0] if tool else self.rigid.nframes - 1
        _, oMf = _scene.neutral_placements(self.rigid)
        oMi, _ = _scene.neutral_placements(self.rigid)
        self._tool_joint = self.rigid.frame_parents[self._tool]
        self._tool_offset = np.linalg.solve(oMi[self._tool_joint], oMf[self._tool])
        self.display(self._neutral_state())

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
        X = poses[self._tool_joint - 1] if self._tool_joint > 0 else np.eye(4)
        return (X @ self._tool_offset)[:3, 3]

    def display(self, state):
        """Shows the robot at one state."""
        for i, X in enumerate(self.joint_poses(state), start=1):
            self._send(self._c.SetTransform(X, self._node(f"joint_{i}")))

    def animate(self, result, *, speed=1.0, fps=30, tool_path=True, play=True, repetitions=1):
        """Animates a SimulationResult of this viewer's model: `speed` 1 is real time, 0.1 ten
        times slower; the tool's path is drawn (with the same magnification)."""
        animation = require("meshcat.animation", "flexdyn.viz")
        t = np.asarray(result.t, float)
        X = np.asarray(result.q, float)
        if X.ndim != 2 or len(X) != len(t) or len(t) < 2:
            raise ValueError("animate: result must be a SimulationResult (t and q with one row per output)")
        if not speed > 0:
            raise ValueError(f"animate: speed must be > 0, got {speed}")
        span = (t[-1] - t[0]) / speed
        frames = max(2, int(round(span * fps)) + 1)
        anim = animation.Animation(default_framerate=fps)
        path = []
        for k in range(frames):
            tk = t[0] + min(k / fps * speed, t[-1] - t[0])
            row = min(int(np.searchsorted(t, tk - 1e-12)), len(t) - 1)
            poses = self.joint_poses(X[row])
            path.append(self.tool_position(poses))
            with anim.at_frame(_FrameTarget(self._node()), k) as frame:
                for i, P in enumerate(poses, start=1):
                    frame[f"joint_{i}"].set_transform(P)
        if tool_path:
            pts = np.array(path).T.astype(np.float32)
            line = self._g.Line(self._g.PointsGeometry(pts), self._g.LineBasicMaterial(color=_scene.TOOL_COLOR))
            self._send(self._c.SetObject(line, path=self._path.Path(("meshcat", self.name + "_tool_path"))))
        self._send(self._c.SetAnimation(anim, play=play, repetitions=repetitions))
        self._t0, self._speed = float(t[0]), float(speed)
        scale = f"deformation x {self.deformation_scale:g}" if self.compliant is not None else "rigid"
        self._label = f"{self.rigid.name}: {scale}, speed x {speed:g}"
        return anim

    # ---- export ----------------------------------------------------------------------------------
    def html(self, title=None):
        """The scene (and its animation) as one self-contained HTML page."""
        require("umsgpack", "flexdyn.viz")
        return _html.page(self.commands, title=title or f"flexdyn: {self.rigid.name}", label=self._label,
                          t0=self._t0, speed=self._speed)

    def save_html(self, path, title=None):
        """Writes html() to `path`; returns the path."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.html(title))
        return path

    def url(self):
        """The live viewer's address (live=True), else None."""
        return self._vis.url() if self._vis is not None else None


class _FrameTarget:
    """What meshcat's Animation.at_frame needs of a visualizer: its path."""

    def __init__(self, path):
        self.path = path


__all__ = ["Viewer", "magnified"]
