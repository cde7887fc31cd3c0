#!/usr/bin/env python3
"""A structure-aware fuzzer of flexdyn's three URDF loaders (issue 14, "A fuzzer of our own").

Input i of a run with seed S is a pure function of (S, i): a seed document (the URDFs in models/
and a few of example-robot-data, some with compliance added to every joint) with one to four
mutations applied (deleted, duplicated and grafted elements, numbers replaced by nan, inf, -1,
1e308, 1e-310 or huge digit strings, empty and dropped attributes, cycles, duplicate names, joint
types, invalid UTF-8, byte flips, truncation, deep nesting, long chains). So a run needs to ship
no corpus, the inputs are reproducible from their index, and the parent regenerates the input of a
worker that crashed or hung instead of the worker writing every input down.

Every input goes through load_urdf_string (rigid; with random floating_base, strict and repair),
load_compliant_urdf_string and load_closed_link_urdf_string, as bytes (so invalid UTF-8 reaches
the C++ side). Each accepted model is evaluated at a few seeded random states: rnea, crba, aba and
random_configuration for the rigid model, compliant_forward_dynamics and closed_link_dynamics
for the others. Outcomes, per input and loader:

  accepted   the model loaded and every result was finite (aba/forward dynamics may raise
             ModelError when the loader warned that the mass matrix is singular)
  refused    the loader raised UrdfError, the documented error of every loader (docs/io.md)
  foreign    a loader or an evaluation raised an exception type that is not documented: not a
             UrdfError from a loader; not a flexdyn.Error / ArgumentError from an evaluation
  nan        an accepted model gave a non-finite result without an error ("NaN-accepted")
  unwarned   an evaluation of an accepted model raised a flexdyn error the loader gave no warning
             about (e.g. aba's singular mass matrix without the loader's warning)
  crash      the worker died of a signal (or, under a sanitizer, exited with its error code)
  hang       one stage of one loader took longer than --timeout seconds

The last five are findings. Workers are subprocesses that each process many inputs; a worker that
crashes or hangs is replaced and the run goes on. Each finding's input is saved under the findings
directory, grouped by a signature (class, loader, stage, exception type, message with numbers and
names blanked), at most --keep inputs per signature, with a JSON file saying how to reproduce it.

Usage:
  python tests/fuzz/urdf_fuzzer.py --inputs 20000 --jobs 2 --findings fuzz-findings/long
  python tests/fuzz/urdf_fuzzer.py --resume --findings fuzz-findings/long   # continue a run
  python tests/fuzz/urdf_fuzzer.py --replay fuzz-findings/long/<sig>/<i>.urdf   # rerun one input

The package under test is whatever `import flexdyn` finds (make sets PYTHONPATH=build/python).
"""
from __future__ import annotations

import argparse
import copy
import hashlib
import json
import math
import mmap
import os
import pathlib
import random
import re
import selectors
import signal
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

REPO = pathlib.Path(__file__).resolve().parents[2]
NS = "https://github.com/flexdyn/urdf"
ET.register_namespace("flexdyn", NS)
FX = "{%s}" % NS

LOADERS = ("rigid", "compliant", "closed")
FINDINGS = ("foreign", "nan", "unwarned", "crash", "hang")
CLASSES = ("accepted", "refused") + FINDINGS

# example-robot-data seeds: small and mid-size arms, legged robots, a hand; with placeholder
# inertias (anymal), links without <inertial> and massless fingers (romeo_laas_small, allegro)
ERD_SEEDS = (
    "ur_description/urdf/ur5_robot.urdf",
    "panda_description/urdf/panda.urdf",
    "solo_description/robots/solo12.urdf",
    "double_pendulum_description/urdf/double_pendulum.urdf",
    "anymal_b_simple_description/robots/anymal.urdf",
    "romeo_description/urdf/romeo_laas_small.urdf",
    "kinova_description/robots/kinova.urdf",
    "allegro_hand_description/urdf/allegro_right_hand.urdf",
)

COMPLIANCE = (
    '<flexdyn:compliance xmlns:flexdyn="%s"><translational stiffness="1e7" damping="100"/>'
    '<rotational stiffness="1e5" damping="1"/>'
    '<actuator drive="gear" gear_ratio="10" rotor_inertia="1e-4" rotor_damping="0" motor_constant="1"/>'
    '</flexdyn:compliance>' % NS)

SPECIAL_NUMBERS = (
    "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "-1", "0", "-0", "1", "1e308", "-1e308", "1.8e308",
    "1e-310", "-1e-310", "5e-324", "1e-320", "2.2e-308", "1e-300", "1e300", "1e200", "-1e200", "1e99999",
    "9" * 400, "1" + "0" * 1000, "0." + "0" * 500 + "1", "1e", "e5", "0x10", "1,5", "--1", "+", ".", "",
    " ", "1 2", "1e-9", "3.14159", "6.2832", "1e16", "2147483648", "-2147483649", "18446744073709551616",
)
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "helical", "spherical",
               "", "Revolute", "revolute ")
DRIVES = ("gear", "direct", "passive", "", "turbo")
BAD_UTF8 = (b"\xff", b"\xfe", b"\xc3\x28", b"\xa0\xa1", b"\xe2\x28\xa1", b"\xf0\x28\x8c\xbc", b"\xed\xa0\x80",
            b"\xc0\xaf", b"\xf8\x88\x80\x80\x80", b"\x80", b"\xe2\x82")
ODDITIES = (b"<!-- comment -->", b"<![CDATA[<robot/>]]>", b"<?pi data?>", b"&#0;", b"&#xD800;", b"&amp;",
            b"&undefined;", b"\x00", b"\xef\xbb\xbf", b'<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa">]>', b"&a;",
            b"</robot>", b"<robot>", b"<link/>", b"<joint/>", b'"', b"<", b">", b"\r\n", b"\t")


# ---------------------------------------------------------------------------------------------
# Seeds and mutations
# ---------------------------------------------------------------------------------------------

def example_robot_data_dir():
    """flexdyn.reference_data's answer, from its source file (the parent does not import flexdyn)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("reference_data", REPO / "python" / "flexdyn" / "reference_data.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.example_robot_data_dir()


def _with_compliance(root):
    """Every revolute, continuous and prismatic joint given a gear-driven compliance element."""
    root = copy.deepcopy(root)
    for j in root.iter("joint"):
        if j.get("type") in ("revolute", "continuous", "prismatic") and j.find(FX + "compliance") is None:
            j.append(ET.fromstring(COMPLIANCE))
    return root


_SEEDS = None


def seeds():
    """[(name, root element)]: models/*.urdf, the example-robot-data seeds, and those with compliance."""
    global _SEEDS
    if _SEEDS is None:
        out = []
        for p in sorted((REPO / "models").glob("*.urdf")):
            out.append((f"models/{p.name}", ET.parse(p).getroot()))
        erd = example_robot_data_dir()
        for rel in ERD_SEEDS if erd else ():
            p = erd / rel
            if p.is_file():
                root = ET.parse(p).getroot()
                out.append((f"erd/{rel}", root))
                out.append((f"erd/{rel}+compliance", _with_compliance(root)))
        _SEEDS = out
    return _SEEDS


_DONORS = None


def _donors():
    """Elements to graft into other documents: compliance blocks, loop joints, frames, inertials."""
    global _DONORS
    if _DONORS is None:
        _DONORS = [e for _, root in seeds() for e in root.iter()
                   if e.tag in (FX + "compliance", FX + "loop_joint", FX + "frame", "inertial", "limit", "dynamics")]
    return _DONORS


def _elements(root):
    """[(parent, child)] for every element below the root."""
    return [(p, c) for p in root.iter() for c in p]


def _numeric_attrs(root):
    out = []
    for e in root.iter():
        for k, v in e.attrib.items():
            if re.search(r"\d", v):
                out.append((e, k))
    return out


def _named(root, tags):
    return [e for e in root.iter() if e.tag in tags and "name" in e.attrib]


def _link_tree(root):
    """child link -> (parent link, joint element) from the tree joints."""
    up = {}
    for j in root.iter("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is not None and c is not None and p.get("link") and c.get("link"):
            up.setdefault(c.get("link"), (p.get("link"), j))
    return up


def m_delete(rng, root):
    pairs = _elements(root)
    if pairs:
        p, c = rng.choice(pairs)
        p.remove(c)
        return f"delete {c.tag}"
    return None


def m_duplicate(rng, root):
    pairs = _elements(root)
    if pairs:
        p, c = rng.choice(pairs)
        p.insert(list(p).index(c) + 1, copy.deepcopy(c))
        return f"duplicate {c.tag}"
    return None


def m_graft(rng, root):
    donors = _donors()
    targets = [e for e in root.iter() if e.tag in ("robot", "joint", "link")]
    if donors and targets:
        d, t = rng.choice(donors), rng.choice(targets)
        t.append(copy.deepcopy(d))
        return f"graft {d.tag} into {t.tag}"
    return None


def m_number(rng, root, inertial_only=False):
    attrs = _numeric_attrs(root)
    if inertial_only:
        inert = {id(e) for i in root.iter("inertial") for e in i.iter()}
        attrs = [(e, k) for e, k in attrs if id(e) in inert] or attrs
    if not attrs:
        return None
    e, k = rng.choice(attrs)
    toks = e.get(k).split()
    special = rng.choice(SPECIAL_NUMBERS)
    if toks and rng.random() < 0.8:
        toks[rng.randrange(len(toks))] = special
        e.set(k, " ".join(toks))
    else:
        e.set(k, special)
    return f"number {e.tag}@{k}={special[:20]}"


def m_tiny_mass(rng, root):
    """Subnormal, tiny or huge masses and inertias (the magnitudes the arithmetic cares about)."""
    val = rng.choice(("1e-310", "5e-324", "1e-308", "2e-308", "1e-200", "1e-160", "1e-30", "1e200", "1e300"))
    hits = [e for e in root.iter("mass")] + [e for e in root.iter("inertia")]
    if not hits:
        return None
    e = rng.choice(hits)
    keys = ["value"] if e.tag == "mass" else [k for k in e.attrib]
    for k in keys if rng.random() < 0.5 else [rng.choice(keys)] if keys else []:
        e.set(k, val if not k.endswith(("xy", "xz", "yz")) else "0")
    return f"magnitude {e.tag}={val}"


def m_empty_attr(rng, root):
    items = [(e, k) for e in root.iter() for k in e.attrib]
    if not items:
        return None
    e, k = rng.choice(items)
    if rng.random() < 0.5:
        e.set(k, rng.choice(("", " ", "\t")))
        return f"empty {e.tag}@{k}"
    del e.attrib[k]
    return f"drop {e.tag}@{k}"


def m_cycle(rng, root):
    """A joint whose child is an ancestor of its parent (or the parent itself)."""
    up = _link_tree(root)
    joints = [j for j in root.iter("joint") if j.find("parent") is not None and j.find("child") is not None]
    if not joints:
        return None
    j = rng.choice(joints)
    p = j.find("parent").get("link")
    if p is None:  # an earlier mutation dropped it
        return None
    chain, seen = [p], {p}
    while chain[-1] in up and up[chain[-1]][0] not in seen:
        seen.add(up[chain[-1]][0])
        chain.append(up[chain[-1]][0])
    target = rng.choice(chain)
    if rng.random() < 0.5:
        j.find("child").set("link", target)
        return f"cycle: joint {j.get('name')} child := ancestor {target}"
    k = copy.deepcopy(j)
    k.set("name", (j.get("name") or "j") + "_cycle")
    k.find("parent").set("link", j.find("child").get("link") or "")
    k.find("child").set("link", target)
    root.append(k)
    return f"cycle: new joint to ancestor {target}"


def m_duplicate_name(rng, root):
    tags = rng.choice((("link",), ("joint",), (FX + "loop_joint", "joint"), (FX + "frame",)))
    named = _named(root, tags)
    if len(named) < 2:
        return None
    a, b = rng.sample(named, 2)
    a.set("name", b.get("name"))
    return f"duplicate name {b.get('name')}"


def m_reference(rng, root):
    refs = [e for e in root.iter() if e.tag in ("parent", "child") or (e.tag == FX + "frame" and "link" in e.attrib)]
    links = [e.get("name") for e in root.iter("link") if e.get("name")]
    if not refs:
        return None
    e = rng.choice(refs)
    name = rng.choice(links + ["missing_link", "", root.get("name") or "robot"]) if links else "missing_link"
    e.set("link", name)
    return f"reference {e.tag} -> {name}"


def m_joint_type(rng, root):
    joints = [e for e in root.iter() if e.tag in ("joint", FX + "loop_joint")]
    if not joints:
        return None
    j = rng.choice(joints)
    t = rng.choice(JOINT_TYPES)
    j.set("type", t)
    return f"type {j.get('name')}={t}"


def m_drive(rng, root):
    acts = list(root.iter("actuator"))
    if not acts:
        return None
    a = rng.choice(acts)
    a.set("drive", rng.choice(DRIVES))
    return f"drive {a.get('drive')}"


def m_swap(rng, root):
    items = [(e, k) for e in root.iter() for k in e.attrib]
    if len(items) < 2:
        return None
    (e1, k1), (e2, k2) = rng.sample(items, 2)
    v1, v2 = e1.get(k1), e2.get(k2)
    e1.set(k1, v2)
    e2.set(k2, v1)
    return f"swap {e1.tag}@{k1} {e2.tag}@{k2}"


TREE_OPS = ((m_delete, 10), (m_duplicate, 8), (m_graft, 6), (m_number, 24),
            (lambda r, t: m_number(r, t, inertial_only=True), 8), (m_tiny_mass, 6), (m_empty_attr, 8),
            (m_cycle, 5), (m_duplicate_name, 5), (m_reference, 5), (m_joint_type, 5), (m_drive, 3),
            (m_swap, 4))


def _insert_at_attr(rng, data, payload):
    """payload inserted inside a random attribute value (names end up in error messages)."""
    starts = [m.end() for m in re.finditer(rb'name="', data)] or [m.end() for m in re.finditer(rb'="', data)]
    pos = rng.choice(starts) if starts and rng.random() < 0.8 else rng.randrange(len(data) + 1)
    return data[:pos] + payload + data[pos:]


def t_bitflip(rng, data):
    if not data:
        return data, None
    b = bytearray(data)
    n = rng.choice((1, 1, 2, 4, 8))
    for _ in range(n):
        k = rng.randrange(len(b))
        b[k] ^= 1 << rng.randrange(8)
    return bytes(b), f"flip {n} bits"


def t_byteset(rng, data):
    if not data:
        return data, None
    b = bytearray(data)
    k = rng.randrange(len(b))
    b[k] = rng.choice((0, 0xFF, ord("<"), ord(">"), ord('"'), ord("&"), ord("/"), ord("="), rng.randrange(256)))
    return bytes(b), f"set byte {k}"


def t_truncate(rng, data):
    k = rng.randrange(len(data) + 1)
    return data[:k], f"truncate at {k}/{len(data)}"


def t_bad_utf8(rng, data):
    seq = rng.choice(BAD_UTF8)
    return _insert_at_attr(rng, data, seq), f"invalid utf-8 {seq!r}"


def t_oddity(rng, data):
    seq = rng.choice(ODDITIES)
    pos = rng.randrange(len(data) + 1)
    return data[:pos] + seq + data[pos:], f"insert {seq[:24]!r}"


def _log_uniform_int(rng, lo, hi):
    return int(round(math.exp(rng.uniform(math.log(lo), math.log(hi)))))


def t_deep_nest(rng, data, max_depth):
    """Thousands of nested unknown elements inside <robot> or inside a <link>."""
    n = _log_uniform_int(rng, 100, max_depth)
    tag = rng.choice((b"x", b"flexdyn:x", b"visual", b"link"))
    nest = (b"<" + tag + b">") * n + (b"</" + tag + b">") * n
    m = re.search(rb"<link[^>]*[^/]>", data) if rng.random() < 0.5 else None
    pos = m.end() if m else data.rfind(b"</robot>")
    if pos < 0:
        pos = len(data)
    return data[:pos] + nest + data[pos:], f"deep nesting {n} <{tag.decode()}>"


def t_long_chain(rng, data, max_links):
    """A serial chain of n links hung from the first link of the document."""
    n = _log_uniform_int(rng, 100, max_links)
    m = re.search(rb'<link\s+name="([^"]*)"', data)
    root = m.group(1).decode("utf-8", "replace") if m else "base"
    comp = COMPLIANCE.replace(' xmlns:flexdyn="%s"' % NS, "") if rng.random() < 0.5 else ""
    parts = []
    parent = root
    for k in range(n):
        parts.append(f'<joint name="chain_j{k}" type="revolute"><parent link="{parent}"/><child link="chain_l{k}"/>'
                     f'<origin xyz="0 0 0.01"/><axis xyz="0 {k % 2} {1 - k % 2}"/>'
                     f'<limit lower="-1" upper="1" effort="1" velocity="1"/>{comp}</joint>'
                     f'<link name="chain_l{k}"><inertial><origin xyz="0 0 0.005"/><mass value="0.01"/>'
                     f'<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>\n')
        parent = f"chain_l{k}"
    pos = data.rfind(b"</robot>")
    if pos < 0:
        pos = len(data)
    return data[:pos] + "".join(parts).encode() + data[pos:], f"long chain {n} links{' compliant' if comp else ''}"


_NEEDS_ESCAPE = re.compile(r'[&<>"\n]')


def _esc_attr(v):
    if not _NEEDS_ESCAPE.search(v):
        return v
    return v.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;").replace("\n", "&#10;")


def _esc_text(v):
    if not _NEEDS_ESCAPE.search(v):
        return v
    return v.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_TAGS = {}


def serialize(root):
    """The element as UTF-8 XML, flexdyn's namespace written as the prefix flexdyn: (faster than
    ElementTree.tostring, which dominated the generation time)."""
    out = []

    def tag(t):
        n = _TAGS.get(t)
        if n is None:
            n = _TAGS[t] = "flexdyn:" + t[len(FX):] if t.startswith(FX) else t
        return n

    def walk(e, top):
        t = tag(e.tag)
        attrs = "".join(f' {tag(k)}="{_esc_attr(v)}"' for k, v in e.attrib.items())
        if top:
            attrs += f' xmlns:flexdyn="{NS}"'
        if len(e) or e.text:
            out.append(f"<{t}{attrs}>")
            if e.text:
                out.append(_esc_text(e.text))
            for c in e:
                walk(c, False)
            out.append(f"</{t}>")
        else:
            out.append(f"<{t}{attrs}/>")
        if e.tail:
            out.append(_esc_text(e.tail))

    walk(root, True)
    return "".join(out).encode("utf-8")


_SEED_BYTES = {}


def _fresh(name, root):
    """A private copy of a seed document (parsing cached bytes with the C parser beats deepcopy)."""
    if name not in _SEED_BYTES:
        _SEED_BYTES[name] = ET.tostring(root, encoding="utf-8")
    return ET.fromstring(_SEED_BYTES[name])


HEAVY = 0.01  # weight of the deep-nesting and long-chain mutations (23 for the other text mutations)


def generate(seed, index, max_depth=100_000, max_links=100_000, heavy=None):
    """Input `index` of the run `seed`: (bytes, description). Deterministic given the arguments.
    heavy: the weight of deep nesting and long chains (default HEAVY: about 2 in 10,000 inputs
    each; the short run uses 0.15, about 1 in 200)."""
    heavy = HEAVY if heavy is None else heavy
    rng = random.Random(f"flexdyn-urdf-fuzz:{seed}:{index}")
    name, root = rng.choice(seeds())
    root = _fresh(name, root)
    ops = []
    n_ops = rng.choice((1, 1, 1, 2, 2, 3, 4))
    total = sum(w for _, w in TREE_OPS)
    # tree mutations (structure-aware), then text mutations on the serialised document
    n_tree = sum(rng.random() < 0.75 for _ in range(n_ops))
    for _ in range(n_tree):
        x = rng.uniform(0, total)
        for op, w in TREE_OPS:
            x -= w
            if x <= 0:
                break
        d = op(rng, root)
        if d:
            ops.append(d)
    data = serialize(root) if n_tree else _SEED_BYTES[name]
    if rng.random() < 0.7:
        data = b'<?xml version="1.0"?>\n' + data
    text_ops = ((t_bitflip, 6), (t_byteset, 4), (t_truncate, 4), (t_bad_utf8, 5), (t_oddity, 4),
                (lambda r, d: t_deep_nest(r, d, max_depth), heavy), (lambda r, d: t_long_chain(r, d, max_links), heavy))
    ttotal = sum(w for _, w in text_ops)
    for _ in range(n_ops - n_tree):
        x = rng.uniform(0, ttotal)
        for op, w in text_ops:
            x -= w
            if x <= 0:
                break
        data, d = op(rng, data)
        if d:
            ops.append(d)
    options = {"floating_base": rng.random() < 0.25, "strict": rng.random() < 0.1,
               "repair": "clamp" if rng.random() < 0.25 else None,
               "compliant_floating_base": rng.random() < 0.25}
    return data, {"seed_document": name, "mutations": ops, "options": options}


# ---------------------------------------------------------------------------------------------
# The worker: loads and evaluates inputs, reports one line per input
# ---------------------------------------------------------------------------------------------

STAGES = ("load", "random_configuration", "integrate", "rnea", "crba", "aba", "compliant_forward_dynamics",
          "closed_link_dynamics", "setup")
PROGRESS = struct.Struct("<qqqq")  # index, loader, stage, sequence number
CRBA_MAX_NV = 400          # crba's nv x nv matrix: skipped on the long chains
# the loader's warning that forward dynamics is undefined about a joint (docs/io.md)
SINGULAR_WARNING = re.compile(r"forward dynamics \(aba\) is undefined there")
JOINT_IN_ERROR = re.compile(r"about joint '([^']*)'")


# the loader's warning that an inertia is physically inconsistent (docs/io.md): the mass matrix is
# then checked at two configurations only, and may be indefinite at others, where aba refuses
INCONSISTENT_WARNING = re.compile(r"not positive semi-definite|triangle inequality|zero mass but a rotational")


def warned_about(warnings, error=None):
    """Whether the loader warned that forward dynamics is undefined, about the joint that `error`
    (an exception from aba) names when it names one, or that an inertia is inconsistent."""
    if any(INCONSISTENT_WARNING.search(w) for w in warnings):
        return True
    hits = [w for w in warnings if SINGULAR_WARNING.search(w)]
    m = JOINT_IN_ERROR.search(str(error)) if error is not None else None
    if m:
        return any(f"joint '{m.group(1)}'" in w for w in hits)
    return bool(hits)


class Finding(Exception):
    def __init__(self, cls, stage, detail):
        super().__init__(detail)
        self.cls, self.stage, self.detail = cls, stage, detail


def _finite(x):
    import numpy as np
    return bool(np.all(np.isfinite(np.asarray(x, dtype=float))))


class Worker:
    def __init__(self, fd, progress_path, max_depth, max_links, states, heavy=None):
        import numpy as np
        import flexdyn
        self.np, self.fd = np, flexdyn
        self.out = os.fdopen(fd, "w", buffering=1)
        self.max_depth, self.max_links, self.states, self.heavy = max_depth, max_links, states, heavy
        f = open(progress_path, "r+b")
        self.progress = mmap.mmap(f.fileno(), PROGRESS.size)
        self.seq = 0

    def mark(self, index, loader, stage):
        self.seq += 1
        PROGRESS.pack_into(self.progress, 0, index, loader, STAGES.index(stage), self.seq)

    def flexdyn_error(self, e):
        return isinstance(e, (self.fd.Error, self.fd.ArgumentError))

    def call(self, index, loader, stage, f, *args, **kw):
        """f(*args) with the stage marked; a non-flexdyn exception is a foreign finding."""
        self.mark(index, loader, stage)
        try:
            return f(*args, **kw)
        except Exception as e:  # noqa: BLE001 - every exception is classified
            if self.flexdyn_error(e):
                raise
            raise Finding("foreign", stage, f"{type(e).__module__}.{type(e).__name__}: {e}") from None

    def check(self, stage, x):
        if not _finite(x):
            raise Finding("nan", stage, f"{stage} returned a non-finite value")
        return x

    def load(self, index, loader, data, opt):
        fd = self.fd
        self.mark(index, loader, "load")
        try:
            if loader == 0:
                return fd.load_urdf_string(data, floating_base=opt["floating_base"], source_name="fuzz.urdf",
                                           strict=opt["strict"], repair=opt["repair"])
            if loader == 1:
                return fd.load_compliant_urdf_string(data, floating_base=opt["compliant_floating_base"],
                                                     source_name="fuzz.urdf")
            return fd.load_closed_link_urdf_string(data, source_name="fuzz.urdf")
        except fd.UrdfError:
            raise
        except Exception as e:  # noqa: BLE001
            raise Finding("foreign", "load", f"{type(e).__module__}.{type(e).__name__}: {e}") from None

    def guarded(self, index, loader, stage, warnings, f, *args, by_joint=True):
        """An evaluation that may refuse with ModelError only when the loader warned that forward
        dynamics is undefined (about the joint the error names, when by_joint); any other flexdyn
        error on an accepted model is an unwarned finding. warnings=None: no refusal allowed."""
        try:
            return self.call(index, loader, stage, f, *args)
        except Finding:
            raise
        except Exception as e:  # noqa: BLE001 - flexdyn errors only, call() converted the rest
            if (warnings is not None and isinstance(e, self.fd.ModelError)
                    and warned_about(warnings, e if by_joint else None)):
                return None
            raise Finding("unwarned", stage, f"{type(e).__name__}: {e}") from None

    def eval_rigid(self, index, m, rng):
        fd, np = self.fd, self.np
        d = self.call(index, 0, "setup", m.create_data)
        q0 = self.call(index, 0, "setup", fd.neutral, m)
        r = self.guarded(index, 0, "random_configuration", None, fd.random_configuration, m, int(rng.integers(2**32)))
        self.check("random_configuration", r)
        for _ in range(self.states if m.nv < 1000 else 1):
            q = self.check("integrate", self.guarded(index, 0, "integrate", None, fd.integrate, m, q0,
                                                     rng.normal(size=m.nv)))
            v, a, tau = (rng.normal(size=m.nv) for _ in range(3))
            self.check("rnea", self.guarded(index, 0, "rnea", None, fd.rnea, m, d, q, v, a))
            if m.nv <= CRBA_MAX_NV:
                self.check("crba", self.guarded(index, 0, "crba", None, fd.crba, m, d, q))
            dd = self.guarded(index, 0, "aba", m.warnings, fd.aba, m, d, q, v, tau)
            if dd is not None:
                self.check("aba", dd)

    def eval_compliant(self, index, cm, rng):
        fd = self.fd
        cd = self.call(index, 1, "setup", cm.create_data)
        rigid, aug = cm.rigid, cm.augmented
        for _ in range(self.states if aug.nv < 6000 else 1):
            qr = self.check("integrate", self.guarded(index, 1, "integrate", None, fd.integrate, rigid,
                                                      fd.neutral(rigid), rng.normal(size=rigid.nv)))
            q = self.guarded(index, 1, "setup", None, cm.undeformed_configuration, qr)
            v = self.guarded(index, 1, "setup", None, cm.undeformed_velocity, qr, rng.normal(size=rigid.nv))
            self.check("setup", q)
            self.check("setup", v)
            q = self.guarded(index, 1, "integrate", None, fd.integrate, aug, q, 1e-3 * rng.normal(size=aug.nv))
            self.check("integrate", q)
            dd = self.guarded(index, 1, "compliant_forward_dynamics", cm.rigid.warnings,
                              fd.compliant_forward_dynamics, cm, cd, q, v, rng.normal(size=cm.nu), by_joint=False)
            if dd is not None:
                self.check("compliant_forward_dynamics", dd)

    def eval_closed(self, index, m, rng):
        fd, np = self.fd, self.np
        data = self.call(index, 2, "setup", fd.ClosedLinkData, m)
        x0 = self.call(index, 2, "setup", fd.ClosedLinkState, m)
        q0, v0 = self.guarded(index, 2, "setup", None, fd.pack_closed_link_state, m, x0)
        for _ in range(self.states if m.nv < 6000 else 1):
            q = q0 + 0.05 * rng.normal(size=q0.size)
            v = rng.normal(size=v0.size)
            x = self.guarded(index, 2, "setup", None, fd.unpack_closed_link_state, m, q, v)
            out = self.guarded(index, 2, "closed_link_dynamics", None, fd.closed_link_dynamics, m, data, x,
                               rng.normal(size=m.nu))
            bad = [k for k, val in out.as_dict().items() if not _finite(val)]
            if bad:
                raise Finding("nan", "closed_link_dynamics", f"closed_link_dynamics: non-finite {', '.join(bad)}")

    def run_one(self, index, data, opt, first_loader=0):
        """[[class, stage, detail], ...] per loader, from first_loader on."""
        np = self.np
        res = []
        for loader in range(first_loader, 3):
            rng = np.random.default_rng([index, loader, 14])
            try:
                try:
                    m = self.load(index, loader, data, opt)
                except self.fd.UrdfError:
                    res.append(["refused", "load", "UrdfError"])
                    continue
                (self.eval_rigid, self.eval_compliant, self.eval_closed)[loader](index, m, rng)
                res.append(["accepted", "", "warned" if loader < 2 and (m.warnings if loader == 0 else
                                                                           m.rigid.warnings) else ""])
            except Finding as f:
                res.append([f.cls, f.stage, f.detail[:2000]])
            except Exception as e:  # noqa: BLE001 - a flexdyn error that escaped a stage: setup
                res.append(["unwarned", "setup", f"{type(e).__name__}: {e}"[:2000]])
        return res

    def serve(self, seed):
        import warnings
        warnings.simplefilter("ignore")  # model.warnings is read instead
        for line in sys.stdin:
            a, b, first = map(int, line.split())
            for i in range(a, b):
                data, desc = generate(seed, i, self.max_depth, self.max_links, self.heavy)
                f = first if i == a else 0  # the loaders after one that crashed or hung on input a
                res = self.run_one(i, data, desc["options"], f)
                self.out.write(json.dumps([i, f, res]) + "\n")
            self.out.write("D\n")


def worker_main(args):
    # the protocol keeps the original stdout; whatever the engine prints goes to stderr
    fd = os.dup(1)
    os.dup2(2, 1)
    Worker(fd, args.progress, args.max_depth, args.max_links, args.states, args.heavy).serve(args.seed)


# ---------------------------------------------------------------------------------------------
# The parent: hands out chunks, watches the workers, saves findings
# ---------------------------------------------------------------------------------------------

def signature(cls, loader, stage, detail, desc):
    """What makes two findings the same: class, loader, stage, and the message with names, numbers
    and bytes blanked (for non-finite results the stage alone; for foreign exceptions the type and
    the start of the message)."""
    msg = detail.split("\n")[0]
    if cls == "nan":
        msg = ""
    msg = re.sub(r"0x[0-9a-fA-F]+|\\x[0-9a-fA-F]{2}", "N", msg)
    msg = re.sub(r"'[^']*'", "'_'", msg)
    msg = re.sub(r"\[[^\]]*\]", "[_]", msg)
    msg = re.sub(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", "N", msg)
    msg = re.sub(r"\S*fuzz\.urdf\S*", "fuzz.urdf", msg)
    msg = msg[:60] if cls == "foreign" else msg[:120]
    if cls in ("crash", "hang"):
        big = sorted({m.split()[0] + " " + m.split()[1] for m in desc["mutations"]
                      if m.startswith(("deep nesting", "long chain"))})
        msg += " " + (",".join(big) if big else "other")
    return f"{cls}|{LOADERS[loader]}|{stage}|{msg}"


def slug(sig):
    cls, loader, stage, _ = sig.split("|", 3)
    return f"{cls}-{loader}-{stage or 'none'}-{hashlib.sha1(sig.encode()).hexdigest()[:8]}"


class Run:
    def __init__(self, args):
        self.args = args
        self.dir = pathlib.Path(args.findings).resolve()
        self.dir.mkdir(parents=True, exist_ok=True)
        self.state_path = self.dir / "state.json"
        self.counts = {l: {c: 0 for c in CLASSES} for l in LOADERS}
        self.sigs = {}          # signature -> {"count", "inputs": [paths], "first": index}
        self.done = set()       # completed chunk starts
        self.start = 0
        self.elapsed0 = 0.0
        self.inputs_done = 0
        if args.resume and self.state_path.exists():
            st = json.loads(self.state_path.read_text())
            # --inputs on a resumed run: the new total (counted from the run's first input)
            self.args.seed, self.args.inputs = st["seed"], args.inputs or st["inputs"]
            for k in ("max_depth", "max_links", "heavy", "states"):
                setattr(self.args, k, st["generation"][k])
            self.start, self.counts, self.sigs = st["done_upto"], st["counts"], st["signatures"]
            self.elapsed0, self.inputs_done = st["elapsed"], st["done_upto"] - st["first"]
            self.first = st["first"]
        else:
            self.first = self.start = args.start
        self.inputs_before = self.inputs_done  # done by the sessions this one resumes
        self.tmp = tempfile.TemporaryDirectory(prefix="flexdyn-fuzz-")

    # --- findings -------------------------------------------------------------------------
    def record(self, index, loader, cls, stage, detail, extra=None):
        self.counts[LOADERS[loader]][cls] += 1
        if cls not in FINDINGS:
            return
        gen = lambda: generate(self.args.seed, index, self.args.max_depth, self.args.max_links,  # noqa: E731
                               self.args.heavy)
        data = desc = None
        if cls in ("crash", "hang"):
            try:
                data, desc = gen()
            except Exception as e:  # noqa: BLE001 - a bug of the generator: the worker died of it too
                data, desc = b"", {"mutations": [], "generator_error": f"{type(e).__name__}: {e}"}
        sig = signature(cls, loader, stage, detail, desc)
        s = self.sigs.setdefault(sig, {"count": 0, "inputs": [], "first": index, "class": cls,
                                       "loader": LOADERS[loader], "stage": stage, "detail": detail[:500]})
        s["count"] += 1
        if len(s["inputs"]) < self.args.keep:
            if data is None:
                data, desc = gen()
            d = self.dir / slug(sig)
            d.mkdir(exist_ok=True)
            p = d / f"{index}.urdf"
            p.write_bytes(data)
            info = {"seed": self.args.seed, "index": index, "heavy": self.args.heavy,
                    "max_depth": self.args.max_depth, "max_links": self.args.max_links, "loader": LOADERS[loader], "class": cls,
                    "stage": stage, "detail": detail, "signature": sig, "bytes": len(data), **desc,
                    "replay": f"python tests/fuzz/urdf_fuzzer.py --replay {p}"}
            if extra:
                info.update(extra)
            (d / f"{index}.json").write_text(json.dumps(info, indent=1) + "\n")
            s["inputs"].append(str(p))

    # --- workers --------------------------------------------------------------------------
    def spawn(self, k):
        prog = pathlib.Path(self.tmp.name) / f"progress{k}"
        prog.write_bytes(b"\0" * PROGRESS.size)
        err = open(pathlib.Path(self.tmp.name) / f"stderr{k}", "w+b")
        cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--seed", str(self.args.seed),
               "--progress", str(prog), "--max-depth", str(self.args.max_depth),
               "--max-links", str(self.args.max_links), "--states", str(self.args.states),
               "--heavy", str(self.args.heavy)]

        def limit():
            os.setsid()
            if self.args.memory_limit_mb:
                import resource
                lim = self.args.memory_limit_mb << 20
                resource.setrlimit(resource.RLIMIT_AS, (lim, lim))

        p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err, preexec_fn=limit,
                             bufsize=0)
        f = open(prog, "r+b")
        w = {"proc": p, "err": err, "progress": mmap.mmap(f.fileno(), PROGRESS.size), "chunk": None,
             "next": None, "buf": b"", "seq": -1, "since": time.monotonic(), "k": k}
        return w

    def progress_of(self, w):
        return PROGRESS.unpack_from(w["progress"], 0)

    def stderr_tail(self, w):
        w["err"].flush()
        w["err"].seek(0, os.SEEK_END)
        n = w["err"].tell()
        w["err"].seek(max(0, n - 6000))
        return w["err"].read().decode("utf-8", "replace")

    def assign(self, w, queue):
        if not queue:
            w["chunk"] = None
            return False
        a, b, first = queue.pop(0)
        w["chunk"], w["next"] = (a, b), a
        w["since"] = time.monotonic()
        w["proc"].stdin.write(f"{a} {b} {first}\n".encode())
        return True

    def fail(self, w, cls, queue, how):
        """The worker died (crash) or was killed (hang) while on input w['next']: record, requeue the rest."""
        index, loader, stage, _ = self.progress_of(w)
        a, b = w["chunk"]
        if not (a <= index < b) or index < w["next"]:
            index, loader, stage = w["next"], 0, STAGES.index("setup")
        extra = {"how": how, "stderr_tail": self.stderr_tail(w)}
        self.record(index, loader, cls, STAGES[stage], how, extra)
        # a new worker goes on with the next loader of the same input, then the rest of the chunk
        if loader < 2:
            queue.insert(0, (index, b, loader + 1))
        else:
            self.inputs_done += 1
            self.completed_indices.add(index)
            if index + 1 < b:
                queue.insert(0, (index + 1, b, 0))

    def run(self):
        a = self.args
        end = self.first + a.inputs
        chunks = list(range(self.start, end, a.chunk))
        queue = [(c, min(c + a.chunk, end), 0) for c in chunks]
        self.completed_indices = set()
        sel = selectors.DefaultSelector()
        workers = []
        for k in range(min(a.jobs, len(queue))):
            w = self.spawn(k)
            workers.append(w)
            sel.register(w["proc"].stdout, selectors.EVENT_READ, w)
            self.assign(w, queue)
        t0 = time.monotonic()
        last_report = t0
        contiguous = self.start
        try:
            while any(w["chunk"] for w in workers):
                for key, _ in sel.select(timeout=0.25):
                    w = key.data
                    chunk = os.read(w["proc"].stdout.fileno(), 1 << 16)
                    if not chunk:  # EOF: the worker died
                        sel.unregister(w["proc"].stdout)
                        rc = w["proc"].wait()
                        how = (f"killed by signal {signal.Signals(-rc).name}" if rc < 0 else f"exit status {rc}")
                        if w["chunk"]:
                            self.fail(w, "crash", queue, how)
                        self.replace(w, workers, sel, queue)
                        continue
                    w["buf"] += chunk
                    *lines, w["buf"] = w["buf"].split(b"\n")
                    for line in lines:
                        if line == b"D":
                            self.completed_indices.update(range(*w["chunk"]))
                            self.assign(w, queue)
                            continue
                        i, first, res = json.loads(line)
                        for loader, (cls, stage, detail) in enumerate(res, start=first):
                            self.record(i, loader, cls, stage, detail)
                        self.inputs_done += 1
                        self.completed_indices.add(i)
                        w["next"] = i + 1
                        w["since"] = time.monotonic()
                now = time.monotonic()
                for w in list(workers):
                    if not w["chunk"]:
                        continue
                    p = self.progress_of(w)
                    if p[3] != w["seq"]:
                        w["seq"], w["since"] = p[3], now
                    elif now - w["since"] > a.timeout:
                        os.killpg(w["proc"].pid, signal.SIGKILL)
                        sel.unregister(w["proc"].stdout)
                        w["proc"].wait()
                        self.fail(w, "hang", queue, f"no progress for {a.timeout:g} s (one stage of one loader)")
                        self.replace(w, workers, sel, queue)
                while contiguous in self.completed_indices:
                    self.completed_indices.discard(contiguous)
                    contiguous += 1
                if now - last_report >= a.report_every:
                    last_report = now
                    self.report(now - t0, end, contiguous)
                    self.save(contiguous, now - t0)
        except KeyboardInterrupt:
            self.save(contiguous, time.monotonic() - t0)
            print(f"interrupted: state saved in {self.state_path}; continue with --resume", flush=True)
            raise
        finally:
            for w in workers:
                if w["proc"].poll() is None:
                    w["proc"].stdin.close()
                    try:
                        w["proc"].wait(timeout=5)
                    except subprocess.TimeoutExpired:
                        os.killpg(w["proc"].pid, signal.SIGKILL)
                        w["proc"].wait()
        elapsed = time.monotonic() - t0
        self.save(contiguous, elapsed)
        self.report(elapsed, end, contiguous, final=True)
        return self.summary(elapsed)

    def replace(self, w, workers, sel, queue):
        k = workers.index(w)
        w["err"].close()
        nw = self.spawn(w["k"])
        workers[k] = nw
        sel.register(nw["proc"].stdout, selectors.EVENT_READ, nw)
        self.assign(nw, queue)

    # --- reporting ------------------------------------------------------------------------
    def save(self, contiguous, elapsed):
        st = {"seed": self.args.seed, "generation": {k: getattr(self.args, k) for k in
                                                     ("max_depth", "max_links", "heavy", "states")},
              "first": self.first, "inputs": self.args.inputs, "done_upto": contiguous,
              "elapsed": self.elapsed0 + elapsed, "counts": self.counts, "signatures": self.sigs}
        tmp = self.state_path.with_suffix(".tmp")
        tmp.write_text(json.dumps(st, indent=1) + "\n")
        tmp.replace(self.state_path)

    def report(self, elapsed, end, contiguous, final=False):
        n = self.inputs_done
        rate = (n - self.inputs_before) / elapsed if elapsed > 0 else 0.0
        left = end - contiguous
        before = f" ({self.inputs_before} before --resume)" if self.inputs_before else ""
        parts = [f"{'done' if final else 'progress'}: {n} inputs{before}, {elapsed:.1f} s in this session "
                 f"({rate:.0f} inputs/s, {3 * rate:.0f} loader calls/s), {left} left"]
        for l in LOADERS:
            c = self.counts[l]
            parts.append(f"  {l:9s} " + " ".join(f"{k}={c[k]}" for k in CLASSES if c[k]))
        parts.append(f"  distinct findings: {len(self.sigs)}")
        if final:
            for sig, s in sorted(self.sigs.items()):
                parts.append(f"    [{s['count']}x] {sig}")
                parts.append(f"          {s['inputs'][0] if s['inputs'] else ''}")
        print("\n".join(parts), flush=True)

    def summary(self, elapsed):
        return {"inputs": self.inputs_done, "elapsed": elapsed, "counts": self.counts, "findings": self.sigs}


def run(inputs, seed=14, jobs=1, timeout=10.0, findings="fuzz-findings", start=0, chunk=100, keep=3,
        max_depth=100_000, max_links=100_000, states=2, report_every=10.0, memory_limit_mb=None, heavy=HEAVY):
    """Runs the fuzzer from Python (the pytest entry uses this); returns the summary dict."""
    args = argparse.Namespace(inputs=inputs, seed=seed, jobs=jobs, timeout=timeout, findings=findings, start=start,
                              chunk=chunk, keep=keep, max_depth=max_depth, max_links=max_links, states=states,
                              report_every=report_every, resume=False, heavy=heavy,
                              memory_limit_mb=default_memory_limit() if memory_limit_mb is None else memory_limit_mb)
    return Run(args).run()


def default_memory_limit():
    """4 GB of address space per worker, none under a sanitizer (ASan reserves terabytes)."""
    return 0 if "asan" in os.environ.get("LD_PRELOAD", "") else 4096


def replay(path, loaders=LOADERS):
    """Runs one saved input in this process (to debug it: python -X faulthandler ... --replay)."""
    p = pathlib.Path(path)
    info = json.loads(p.with_suffix(".json").read_text()) if p.with_suffix(".json").exists() else {}
    opt = info.get("options") or {"floating_base": False, "strict": False, "repair": None,
                                  "compliant_floating_base": False}
    r, wfd = os.pipe()
    prog = tempfile.NamedTemporaryFile(delete=False)
    prog.write(b"\0" * PROGRESS.size)
    prog.close()
    w = Worker(wfd, prog.name, 0, 0, 2)
    import warnings
    warnings.simplefilter("ignore")
    res = w.run_one(info.get("index", 0), p.read_bytes(), opt)
    for loader, (cls, stage, detail) in zip(LOADERS, res):
        print(f"{loader:9s} {cls:9s} {stage:28s} {detail[:300]}")
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--inputs", type=int, default=None,
                    help="number of inputs (default 20000; with --resume: the run's own number)")
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--start", type=int, default=0, help="index of the first input")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds one stage may take before it is a hang")
    ap.add_argument("--findings", default="fuzz-findings", help="directory for findings and state.json")
    ap.add_argument("--keep", type=int, default=3, help="inputs saved per distinct finding")
    ap.add_argument("--chunk", type=int, default=100, help="inputs handed to a worker at a time")
    ap.add_argument("--max-depth", type=int, default=100_000, help="largest nesting depth generated")
    ap.add_argument("--max-links", type=int, default=100_000, help="longest chain generated")
    ap.add_argument("--states", type=int, default=2, help="random states per accepted model")
    ap.add_argument("--heavy", type=float, default=HEAVY,
                    help=f"weight of deep nesting and long chains (default {HEAVY}; the short run: 0.15)")
    ap.add_argument("--report-every", type=float, default=10.0, help="seconds between progress lines")
    ap.add_argument("--memory-limit-mb", type=int, default=None, help="address-space limit per worker (0: none)")
    ap.add_argument("--resume", action="store_true", help="continue the run recorded in FINDINGS/state.json")
    ap.add_argument("--fail-on-findings", action="store_true", help="exit status 1 when anything was found")
    ap.add_argument("--replay", metavar="URDF", help="run one saved input in this process and print its outcomes")
    ap.add_argument("--show", type=int, metavar="INDEX", help="print input INDEX of --seed and how it was made")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--progress", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker_main(args)
    if args.replay:
        replay(args.replay)
        return 0
    if args.show is not None:
        data, desc = generate(args.seed, args.show, args.max_depth, args.max_links, args.heavy)
        print(json.dumps(desc), file=sys.stderr)
        sys.stdout.buffer.write(data)
        return 0
    if args.memory_limit_mb is None:
        args.memory_limit_mb = default_memory_limit()
    if args.inputs is None and not args.resume:
        args.inputs = 20_000

    def stop(signum, frame):
        raise KeyboardInterrupt

    # Ctrl-C or a kill: save state.json and stop the workers (also when started in the background,
    # where SIGINT is ignored)
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        summary = Run(args).run()
    except KeyboardInterrupt:
        return 130
    return 1 if args.fail_on_findings and summary["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())
