"""What the viewer draws: one scene node per joint of the rigid robot, moving with that joint's
frame, holding the link's geometry: the URDF's <visual> elements when a URDF is given (boxes,
cylinders, spheres and STL/OBJ/DAE meshes), else bones from the joint to each child joint, a
joint marker along the axis (orange for compliant joints) and a ball at the centre of mass."""
import os
import xml.etree.ElementTree as ET

import numpy as np

import flexdyn

COMPLIANT_COLOR = 0xE07020
RIGID_COLOR = 0x8090A0
LINK_COLOR = 0x3070C0
TOOL_COLOR = 0xD02060


def neutral_placements(model):
    """World placements (4x4) of the joints and frames at the neutral configuration."""
    data = model.create_data()
    flexdyn.forward_kinematics(model, data, flexdyn.neutral(model))
    oMi = [np.array(X) for X in data.oMi]
    oMf = [np.array(flexdyn.frame_placement(model, data, f)) for f in range(model.nframes)]
    return oMi, oMf


def characteristic_length(model, placements=None):
    """The robot's size at the neutral configuration (at least 0.1 m): the farthest joint or frame
    from the base. placements: neutral_placements(model), when already computed."""
    oMi, oMf = placements if placements is not None else neutral_placements(model)
    points = np.array([X[:3, 3] for X in oMi + oMf])
    return max(float(np.max(np.linalg.norm(points - points[0], axis=1))), 0.1)


def _along_y(a, b):
    """A transform putting meshcat's cylinder (axis y, centred) from point a to point b."""
    d = b - a
    length = float(np.linalg.norm(d))
    y = d / length
    x = np.cross(y, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(y, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = (a + b) / 2
    return T, length


def link_geometry(model, compliant_joints=()):
    """Per joint (0: the base): [(name, geometry, material, 4x4 offset in the joint frame)]."""
    g = flexdyn._optional.require("meshcat.geometry", "flexdyn.viz")
    oMi, oMf = neutral_placements(model)
    r = 0.02 * characteristic_length(model, (oMi, oMf))
    parts = {i: [] for i in range(model.njoints)}
    names = ["universe"] + list(model.joint_names)
    for i in range(1, model.njoints):
        p = model.parents[i]
        local = np.linalg.solve(oMi[p], oMi[i])  # joint i in its parent's frame
        origin, tip = np.zeros(3), local[:3, 3]
        if np.linalg.norm(tip) > 1e-6 and p > 0:
            T, length = _along_y(origin, tip)
            parts[p].append((f"bone_{names[i]}", g.Cylinder(length, r), g.MeshLambertMaterial(color=LINK_COLOR), T))
        axis = np.asarray(model.joint_axes[i - 1], float)
        if np.linalg.norm(axis) > 0:
            T, length = _along_y(-1.6 * r * axis, 1.6 * r * axis)
            color = COMPLIANT_COLOR if names[i] in compliant_joints else RIGID_COLOR
            parts[i].append(("joint", g.Cylinder(length, 1.5 * r), g.MeshLambertMaterial(color=color), T))
        if model.body_mass(i) > 0:
            T = np.eye(4)
            T[:3, 3] = model.body_com(i)
            parts[i].append(("com", g.Sphere(1.2 * r), g.MeshLambertMaterial(color=LINK_COLOR), T))
    for f, (fname, ftype) in enumerate(zip(model.frame_names, model.frame_types)):
        j = model.frame_parents[f]
        offset = np.linalg.solve(oMi[j], oMf[f])
        if ftype == "body" and j > 0 and np.linalg.norm(offset[:3, 3]) > 1e-6:
            T, length = _along_y(np.zeros(3), offset[:3, 3])  # a link reaching past the last joint (a tool)
            parts[j].append((f"bone_{fname}", g.Cylinder(length, 0.7 * r), g.MeshLambertMaterial(color=LINK_COLOR), T))
        if fname == "tool":
            parts[j].append(("tool", g.Sphere(1.4 * r), g.MeshLambertMaterial(color=TOOL_COLOR), offset))
    return parts


# ---- URDF visuals ------------------------------------------------------------------------------

def _origin(el):
    T = np.eye(4)
    o = el.find("origin") if el is not None else None
    if o is None:
        return T
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    rr, pp, yy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    cr, sr, cp, sp, cy, sy = np.cos(rr), np.sin(rr), np.cos(pp), np.sin(pp), np.cos(yy), np.sin(yy)
    T[:3, :3] = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                          [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                          [-sp, cp * sr, cp * cr]])
    T[:3, 3] = xyz
    return T


def resolve_mesh(filename, urdf_dir, package_dirs):
    """A mesh's file: package://pkg/path looked up under each of package_dirs (and the URDF's
    folders above), file:// and relative paths from the URDF's folder; None when not found."""
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if filename.startswith("package://"):
        rel = filename[len("package://"):]
        pkg, _, rest = rel.partition("/")
        roots = list(package_dirs)
        d = os.path.abspath(urdf_dir)
        while d != os.path.dirname(d):
            roots.append(d)
            d = os.path.dirname(d)
        for root in roots:
            for cand in (os.path.join(root, rel), os.path.join(root, rest)):
                if os.path.isfile(cand):
                    return cand
        return None
    path = filename if os.path.isabs(filename) else os.path.join(urdf_dir, filename)
    return path if os.path.isfile(path) else None


def _visual_geometry(g, geom, urdf_dir, package_dirs):
    """(meshcat geometry, extra 4x4 transform) of a URDF <geometry>, or (None, why)."""
    child = list(geom)[0] if len(geom) else None
    if child is None:
        return None, "an empty <geometry>"
    if child.tag == "box":
        return g.Box([float(v) for v in child.get("size").split()]), np.eye(4)
    if child.tag == "sphere":
        return g.Sphere(float(child.get("radius"))), np.eye(4)
    if child.tag == "cylinder":  # URDF: along z; meshcat: along y
        T = np.eye(4)
        T[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
        return g.Cylinder(float(child.get("length")), float(child.get("radius"))), T
    if child.tag == "mesh":
        path = resolve_mesh(child.get("filename", ""), urdf_dir, package_dirs)
        if path is None:
            return None, f"mesh '{child.get('filename')}' not found (give package_dirs)"
        ext = os.path.splitext(path)[1].lower()
        loaders = {".stl": g.StlMeshGeometry, ".obj": g.ObjMeshGeometry, ".dae": g.DaeMeshGeometry}
        if ext not in loaders:
            return None, f"mesh '{path}': meshcat reads .stl, .obj and .dae, not {ext}"
        T = np.eye(4)
        if child.get("scale"):
            T[:3, :3] = np.diag([float(v) for v in child.get("scale").split()])
        return loaders[ext].from_file(path), T
    return None, f"<{child.tag}> geometry"


def urdf_visuals(model, urdf_path, package_dirs=()):
    """Per joint: the URDF's visual elements on the links it carries (placed through the link's
    body frame); and the list of visuals left out, with the reason."""
    g = flexdyn._optional.require("meshcat.geometry", "flexdyn.viz")
    oMi, oMf = neutral_placements(model)
    root = ET.parse(urdf_path).getroot()
    urdf_dir = os.path.dirname(os.path.abspath(urdf_path))
    parts = {i: [] for i in range(model.njoints)}
    skipped = []
    frames = {n: f for f, (n, t) in enumerate(zip(model.frame_names, model.frame_types)) if t == "body"}
    for link in root.findall("link"):
        name = link.get("name")
        if name not in frames:
            continue
        f = frames[name]
        j = model.frame_parents[f]
        link_in_joint = np.linalg.solve(oMi[j], oMf[f])
        for k, vis in enumerate(link.findall("visual")):
            geom = vis.find("geometry")
            shape, extra = _visual_geometry(g, geom, urdf_dir, package_dirs) if geom is not None else (None, "none")
            if shape is None:
                skipped.append(f"link '{name}' visual {k}: {extra}")
                continue
            color = 0xB0B8C0
            mat = vis.find("material/color")
            if mat is not None and mat.get("rgba"):
                rgba = [float(v) for v in mat.get("rgba").split()]
                color = (int(255 * rgba[0]) << 16) | (int(255 * rgba[1]) << 8) | int(255 * rgba[2])
            T = link_in_joint @ _origin(vis) @ extra
            parts[j].append((f"{name}_{k}", shape, g.MeshLambertMaterial(color=color), T))
    return parts, skipped


# ---- closed-link models (seed ch. 9) ----------------------------------------------------------

def closed_link_geometry(graph):
    """Per link (0: the base): its parts in its centre-of-mass frame: a bone to every joint it
    carries, a joint marker along each joint's axis (orange: gear-driven), a ball at the centre of
    mass, and a ball at each named frame (the tool's colour); and the largest reach of a joint from
    its link's centre (the scene's size)."""
    g = flexdyn._optional.require("meshcat.geometry", "flexdyn.viz")
    reach = max([0.1] + [float(np.linalg.norm(np.asarray(j.frame_ir)[:3, 3])) for j in graph.joints] +
                [float(np.linalg.norm(np.asarray(j.frame_it)[:3, 3])) for j in graph.joints])
    r = 0.03 * reach
    parts = {i: [] for i in range(graph.nlinks + 1)}
    for j in graph.joints:
        for side, link in (("ir", j.ir), ("it", j.it)):
            X = np.asarray(j.frame_ir if side == "ir" else j.frame_it)
            p = X[:3, 3]
            if link > 0 and np.linalg.norm(p) > 1e-6:
                T, length = _along_y(np.zeros(3), p)
                parts[link].append((f"bone_{j.name}", g.Cylinder(length, r), g.MeshLambertMaterial(color=LINK_COLOR), T))
            if side == "it":
                axis = X[:3, :3] @ np.asarray(j.axis, float)
                T, length = _along_y(p - 1.6 * r * axis, p + 1.6 * r * axis)
                color = COMPLIANT_COLOR if j.active else RIGID_COLOR
                parts[link].append((f"joint_{j.name}", g.Cylinder(length, 1.5 * r), g.MeshLambertMaterial(color=color), T))
    for i in range(1, graph.nlinks + 1):
        parts[i].append(("com", g.Sphere(1.2 * r), g.MeshLambertMaterial(color=LINK_COLOR), np.eye(4)))
    for f in graph.frames:
        X = np.asarray(f.placement)
        if f.link > 0 and np.linalg.norm(X[:3, 3]) > 1e-6:  # the link reaching to its frame (a tool)
            T, length = _along_y(np.zeros(3), X[:3, 3])
            parts[f.link].append((f"bone_{f.name}", g.Cylinder(length, 0.7 * r), g.MeshLambertMaterial(color=LINK_COLOR), T))
        parts[f.link].append((f"frame_{f.name}", g.Sphere(1.4 * r), g.MeshLambertMaterial(color=TOOL_COLOR), X))
    return parts, 2 * reach
