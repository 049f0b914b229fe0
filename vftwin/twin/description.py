"""Robot descriptions: the variable-friction hand URDF and the hand mounted on the Franka Panda.

Both are generated from a hand spec (`vftwin-hand/1`), so a plan made for another hand runs on
a matching twin. Hand frame (the planner's): left finger joint at the origin, right joint at
(palm_width, 0, 0), fingers moving in the x-y plane, z = hand normal n_h, a finger at angle
theta points along (cos theta, sin theta, 0). Each finger's joint value *is* that angle.

The Panda description is cut from the installed `pybullet_data/franka_panda/panda.urdf` at
`panda_hand_joint` (Franka hand removed). `panda_urdf` bolts the hand to `panda_link8` by a fixed
joint (one multibody: the `panda-dynamic` arm, whose joint servos are simulated);
`panda_arm_urdf` is the arm alone, the kinematic model of the default `panda` arm, which carries
the hand on a fixed constraint at the same mounting (`PALM_CHAIN`).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from vftwin.model.hand import Hand
from vftwin.storage import atomic_write_text

PAD_THICKNESS = 0.004  # m: pad box thickness behind its surface
FINGER_BODY = 0.008  # m: finger body thickness behind the pad (visual only)
FINGER_EFFORT = 2.5  # N m: Dynamixel MX-28-class stall torque
FINGER_VELOCITY = 4.0  # rad/s
PALM_MASS = 0.30
FINGER_MASS = 0.05
PAD_MASS = 0.01
MOUNT_OFFSET = 0.01  # m: adapter plate between the flange (panda_link8) and the palm top

HAND_LINK = "vf_palm"
LEFT_JOINT, RIGHT_JOINT = "vf_left_joint", "vf_right_joint"
# an actuated palm (the hand file's palm_actuation): the right finger's base is a carriage
# on a prismatic joint along the palm's x axis whose value *is* the palm width (the left
# joint stays at the hand frame's origin, as the planner's frame has it)
PALM_JOINT, PALM_CARRIAGE = "vf_palm_joint", "vf_right_base"
CARRIAGE_MASS = 0.05
LEFT_PAD, RIGHT_PAD = "vf_left_pad", "vf_right_pad"  # high-friction surfaces
LOW_SUFFIX = "_low"  # vf_left_pad_low, vf_right_pad_low: the low-friction inserts


def _f(x: float) -> str:
    return f"{x:.6g}"


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)


def _link(
    name: str,
    mass: float,
    centre: tuple[float, float, float],
    size: tuple[float, float, float],
    rgba: str,
    collide: bool,
    visual_size: tuple[float, float, float] | None = None,
) -> str:
    """A box link; `visual_size` draws a smaller box at the same centre (a link without a
    visual is drawn by PyBullet's renderers from its collision shape, in white)."""
    ixx, iyy, izz = _box_inertia(mass, *size)
    geom = f'<geometry><box size="{_v(*size)}"/></geometry>'
    vgeom = f'<geometry><box size="{_v(*(visual_size or size))}"/></geometry>'
    origin = f'<origin xyz="{_v(*centre)}" rpy="0 0 0"/>'
    coll = f"<collision>{origin}{geom}</collision>" if collide else ""
    return (
        f'<link name="{name}">'
        f'<inertial><origin xyz="{_v(*centre)}" rpy="0 0 0"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>'
        f"</inertial>"
        f'<visual>{origin}{vgeom}<material name="{name}_m"><color rgba="{rgba}"/>'
        f"</material></visual>"
        f"{coll}</link>\n"
    )


def hand_elements(h: Hand) -> tuple[list[str], list[str]]:
    """URDF link and joint snippets of the hand; the base link is HAND_LINK (inertial at origin)."""
    wp, fw, lf, hf = h.palm_width, h.finger_width, h.finger_length, h.pad_height
    t = PAD_THICKNESS
    drive = h.palm_actuation
    span = drive.hi if drive is not None else wp  # the palm reaches the widest right joint
    palm_size = (span + 0.04, 0.02, hf)
    palm_c = (span / 2, -0.015, 0.0)
    ixx, iyy, izz = _box_inertia(PALM_MASS, *palm_size)
    geom = f'<geometry><box size="{_v(*palm_size)}"/></geometry>'
    org = f'<origin xyz="{_v(*palm_c)}" rpy="0 0 0"/>'
    palm = (
        f'<link name="{HAND_LINK}">'
        # inertial at the hand-frame origin so the link frame IK and constraints act on is it
        f'<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{_f(PALM_MASS)}"/>'
        f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/>'
        f"</inertial>"
        f'<visual>{org}{geom}<material name="palm_m"><color rgba="0.6 0.6 0.65 1"/></material>'
        f"</visual><collision>{org}{geom}</collision></link>\n"
    )
    links, joints = [palm], []
    right_parent, right_x = HAND_LINK, wp
    if drive is not None:
        # the carriage (drawn as a small block under the right joint) and its lead-screw joint;
        # the URDF's zero is a width of 0: World sets the joint to the file's palm_width
        links.append(_link(PALM_CARRIAGE, CARRIAGE_MASS, (0.0, -0.015, 0.0),
                           (0.02, 0.022, hf * 1.05), "0.35 0.35 0.4 1", collide=False))
        joints.append(
            f'<joint name="{PALM_JOINT}" type="prismatic"><parent link="{HAND_LINK}"/>'
            f'<child link="{PALM_CARRIAGE}"/><origin xyz="0 0 0" rpy="0 0 0"/>'
            f'<axis xyz="1 0 0"/><limit lower="{_f(drive.lo)}" upper="{_f(drive.hi)}" '
            f'effort="{_f(drive.force)}" velocity="{_f(drive.speed)}"/>'
            f'<dynamics damping="0.0" friction="0.0"/></joint>\n'
        )
        right_parent, right_x = PALM_CARRIAGE, 0.0
    body_w = fw - t + FINGER_BODY
    for side, sign, parent, x0, lo, hi in (
        ("left", -1.0, HAND_LINK, 0.0, 0.2, h.theta_left_max),
        ("right", 1.0, right_parent, right_x, h.theta_right_min, 3.14159 - 0.2),
    ):
        # the pad surface faces the object: -y of the finger for the left, +y for the right
        pad_c = (lf / 2, sign * (fw - t / 2), 0.0)
        body_c = (lf / 2, sign * (fw - t - body_w / 2), 0.0)
        links.append(
            _link(f"vf_{side}_finger", FINGER_MASS, body_c, (lf, body_w, hf), "0.25 0.25 0.3 1",
                  collide=False)
        )
        links.append(_link(f"vf_{side}_pad", PAD_MASS, pad_c, (lf, t, hf), "0.8 0.2 0.2 1",
                           collide=True))
        # the low-friction insert: the same surface as a body of its own; the twin lets the
        # object collide with exactly one of the two (the hardware pushes the insert out)
        # (drawn as a box hidden inside the pad: the pad's own colour shows its state)
        links.append(_link(f"vf_{side}_pad_low", PAD_MASS / 2, pad_c, (lf, t, hf),
                           "0.55 0.85 1.0 1", collide=True,
                           visual_size=(lf / 2, t / 2, hf / 2)))
        joints.append(
            f'<joint name="vf_{side}_joint" type="revolute"><parent link="{parent}"/>'
            f'<child link="vf_{side}_finger"/><origin xyz="{_v(x0, 0, 0)}" rpy="0 0 0"/>'
            f'<axis xyz="0 0 1"/><limit lower="{_f(lo)}" upper="{_f(hi)}" '
            f'effort="{_f(FINGER_EFFORT)}" velocity="{_f(FINGER_VELOCITY)}"/>'
            f'<dynamics damping="0.0" friction="0.0"/></joint>\n'
        )
        for pad in (f"vf_{side}_pad", f"vf_{side}_pad_low"):
            joints.append(
                f'<joint name="{pad}_joint" type="fixed"><parent link="vf_{side}_finger"/>'
                f'<child link="{pad}"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>\n'
            )
    return links, joints


def hand_urdf(h: Hand) -> str:
    links, joints = hand_elements(h)
    body = "".join(links + joints)
    return '<?xml version="1.0"?>\n<robot name="vf_hand">\n' + body + "</robot>\n"


def _panda_arm(panda_file: Path | None, arm_visuals: bool) -> str:
    """The installed Panda's URDF text cut at panda_hand_joint (Franka hand removed), without
    collision shapes, mesh paths made absolute."""
    if panda_file is None:
        import pybullet_data

        panda_file = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    tree = ET.parse(panda_file)
    root = tree.getroot()
    drop = {"panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_grasptarget"}
    for el in list(root):
        if el.tag == "link" and el.get("name") in drop:
            root.remove(el)
        elif el.tag == "joint":
            child = el.find("child")
            if child is not None and child.get("link") in drop:
                root.remove(el)
    # the arm is a positioning device here: it never meets the table or the object, so its
    # collision meshes only cost broad-phase time (measured: about half the step time)
    for link in root.iter("link"):
        for col in list(link.findall("collision")):
            link.remove(col)
        if not arm_visuals:  # nothing renders: the arm's meshes only cost loading time
            for vis in list(link.findall("visual")):
                link.remove(vis)
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename", "")
        if fn.startswith("package://"):
            fn = fn[len("package://"):]
        if not os.path.isabs(fn):
            mesh.set("filename", str((panda_file.parent / fn).resolve()))
    return ET.tostring(root, encoding="unicode")


def panda_arm_urdf(panda_file: Path | None = None, arm_visuals: bool = True) -> str:
    """The Panda alone (cut at panda_hand_joint): the kinematic arm's model for IK and FK."""
    return '<?xml version="1.0"?>\n' + _panda_arm(panda_file, arm_visuals)


def panda_urdf(h: Hand, panda_file: Path | None = None, arm_visuals: bool = True) -> str:
    """The installed Panda cut at panda_hand_joint, with the hand fixed to panda_link8.

    Hand mounting (ours): the flange sits on the palm's top face, its axis along -n_h, the
    fingers pointing along the flange x. With n_h up the Panda is in its usual top-down
    configuration, where IK is exact and the wrist far from its limits.
    """
    body = _panda_arm(panda_file, arm_visuals)
    links, joints = hand_elements(h)
    # hand frame in the flange frame: R = [[0,1,0],[1,0,0],[0,0,-1]], palm top centre at the
    # flange origin plus MOUNT_OFFSET along the flange axis
    top = (h.palm_width / 2, -0.015, h.pad_height / 2 + MOUNT_OFFSET)
    mount_xyz = (-top[1], -top[0], top[2])
    mount = (
        f'<joint name="vf_mount_joint" type="fixed"><parent link="panda_link8"/>'
        f'<child link="{HAND_LINK}"/>'
        f'<origin xyz="{_v(*mount_xyz)}" rpy="3.14159265358979 0 1.5707963267949"/>'
        f"</joint>\n"
    )
    extra = "".join(links + joints) + mount
    return '<?xml version="1.0"?>\n' + body.replace("</robot>", extra + "</robot>")


def fixed_offset(urdf_text: str, joints: tuple[str, ...]) -> tuple[tuple[float, ...],
                                                                   tuple[float, ...]]:
    """The composed origins (xyz, rpy as URDF writes them) of a chain of fixed joints: the
    pose of the last child in the first parent's frame, as (position, quaternion xyzw).
    With URDF_MERGE_FIXED_LINKS the hand frame is this offset from panda_link7."""
    import pybullet as pb

    root = ET.fromstring(urdf_text.split("?>", 1)[-1])
    by_name = {j.get("name"): j for j in root.iter("joint")}
    pos, quat = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
    for name in joints:
        org = by_name[name].find("origin")
        xyz = tuple(float(x) for x in (org.get("xyz") or "0 0 0").split())
        rpy = tuple(float(x) for x in (org.get("rpy") or "0 0 0").split())
        pos, quat = pb.multiplyTransforms(pos, quat, xyz, pb.getQuaternionFromEuler(rpy))
    return tuple(pos), tuple(quat)


PALM_CHAIN = ("panda_joint8", "vf_mount_joint")  # panda_link7 -> vf_palm


def cached_urdf(text: str, stem: str) -> Path:
    """Write a generated URDF once per content into a per-user temp folder; return its path."""
    folder = Path(tempfile.gettempdir()) / f"vftwin-urdf-{os.getuid()}"
    path = folder / f"{stem}-{hashlib.sha1(text.encode()).hexdigest()[:12]}.urdf"
    if not path.is_file():
        atomic_write_text(path, text)
    return path


def obj_text(vertices: np.ndarray) -> str:
    """A convex shape's vertices as an OBJ file's text (its hull's triangles)."""
    import trimesh

    hull = trimesh.convex.convex_hull(np.asarray(vertices, dtype=float))
    lines = [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in hull.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in hull.faces]
    return "\n".join(lines) + "\n"
