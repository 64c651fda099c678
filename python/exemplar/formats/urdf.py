"""The robot description, read once for every Python reader of the URDF: its
joints in file order (Exemplar's joint order: the revolute and continuous ones
are the actuated joints, as in the planner, the firmware and the simulator),
their limits, each link's visual shapes, and forward kinematics from the root
link at the world origin.

    robot = Robot(ROOT / "data/robot/humanoid.urdf")
    robot.actuated                     # ["b_yaw", ..., "l_wrist"]
    robot.limits["r_elbow"]            # Limit(lower, upper, velocity, effort)
    poses = robot.link_poses(q)        # link name -> 4x4 world pose
"""
from __future__ import annotations

import pathlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from exemplar.formats.geometry import axis_angle_matrix, rpy_matrix

ROOT = pathlib.Path(__file__).resolve().parents[3]
DEFAULT_URDF = ROOT / "data" / "robot" / "humanoid.urdf"
ACTUATED = ("revolute", "continuous")


@dataclass(frozen=True)
class Limit:
    lower: float
    upper: float
    velocity: float
    effort: float


def _xyz(text, default="0 0 0"):
    return np.array([float(v) for v in (text or default).split()], float)


def origin_transform(origin):
    """The 4x4 transform of a URDF <origin xyz rpy> element (identity if None)."""
    t = np.eye(4)
    if origin is not None:
        t[:3, :3] = rpy_matrix(_xyz(origin.get("rpy")))
        t[:3, 3] = _xyz(origin.get("xyz"))
    return t


class Robot:
    """A URDF: name, joints (dicts with name, type, parent, child, origin 4x4, axis),
    `actuated` joint names in file order, `limits` of those, link visuals."""

    def __init__(self, path=DEFAULT_URDF):
        self.path = pathlib.Path(path)
        try:
            root = ET.parse(self.path).getroot()
        except (OSError, ET.ParseError) as e:
            raise ValueError(f"robot {path}: {e}") from e
        self.name = root.get("name", "")
        colours = {m.get("name"): m.find("color").get("rgba") for m in root.findall("material")
                   if m.find("color") is not None}
        self.visuals = {}
        for link in root.findall("link"):
            shapes = []
            for v in link.findall("visual"):
                g = v.find("geometry")
                if g is None or len(g) == 0:
                    continue
                mat = v.find("material")
                rgba = None
                if mat is not None:
                    c = mat.find("color")
                    rgba = c.get("rgba") if c is not None else colours.get(mat.get("name"))
                colour = tuple(float(x) for x in (rgba or "0.7 0.7 0.7 1").split())
                shapes.append((origin_transform(v.find("origin")), g[0].tag, g[0].attrib, colour))
            self.visuals[link.get("name")] = shapes
        self.joints = []
        self.limits: dict[str, Limit] = {}
        children = set()
        for j in root.findall("joint"):
            children.add(j.find("child").get("link"))
            self.joints.append({"name": j.get("name"), "type": j.get("type"), "parent": j.find("parent").get("link"),
                                "child": j.find("child").get("link"), "origin": origin_transform(j.find("origin")),
                                "axis": _xyz(j.find("axis").get("xyz") if j.find("axis") is not None else None, "1 0 0")})
            lim = j.find("limit")
            if j.get("type") in ACTUATED and lim is not None:
                self.limits[j.get("name")] = Limit(*(float(lim.get(k, "nan")) for k in ("lower", "upper", "velocity", "effort")))
        roots = [name for name in self.visuals if name not in children]
        if len(roots) != 1:
            raise ValueError(f"robot {path}: expected one root link, found {roots}")
        self.root = roots[0]
        self.actuated = [j["name"] for j in self.joints if j["type"] in ACTUATED]

    def link_poses(self, q):
        """World 4x4 pose of every link for joint angles q (in self.actuated order)."""
        if len(q) < len(self.actuated):
            raise ValueError(f"{len(q)} joint angles for {len(self.actuated)} joints")
        angle = dict(zip(self.actuated, q))
        poses = {self.root: np.eye(4)}
        pending = list(self.joints)
        while pending:
            progressed = False
            for j in list(pending):
                if j["parent"] in poses:
                    r = np.eye(4)
                    if j["name"] in angle:
                        r[:3, :3] = axis_angle_matrix(j["axis"], angle[j["name"]])
                    poses[j["child"]] = poses[j["parent"]] @ j["origin"] @ r
                    pending.remove(j)
                    progressed = True
            if not progressed:
                raise ValueError("the URDF's joints do not form a tree from its root")
        return poses

    def primitives(self, q):
        """The visual shapes in the world: ("sphere", centre, radius, colour),
        ("cylinder", end0, end1, radius, colour), ("box", 8 corners, colour)."""
        out = []
        for link, pose in self.link_poses(q).items():
            for origin, kind, attrib, colour in self.visuals.get(link, []):
                t = pose @ origin
                if kind == "sphere":
                    out.append(("sphere", t[:3, 3], float(attrib["radius"]), colour))
                elif kind == "cylinder":
                    h = 0.5 * float(attrib["length"])
                    out.append(("cylinder", (t @ [0, 0, -h, 1])[:3], (t @ [0, 0, h, 1])[:3], float(attrib["radius"]), colour))
                elif kind == "box":
                    sx, sy, sz = 0.5 * _xyz(attrib["size"])
                    corners = [(t @ [a * sx, b * sy, c * sz, 1])[:3] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
                    out.append(("box", np.array(corners), colour))
        return out

    def hand_centres(self, q, offset=(0, 0, -0.08)):
        poses = self.link_poses(q)
        return [(poses[name] @ [*offset, 1])[:3] for name in ("r_hand", "l_hand")]
