"""Draw a simulated run like the paper's Fig 10: the humanoid and the box at
fixed intervals, side by side, from a recorded LCM log of sim_truth_t.

    python -m exemplar.plots.filmstrip LOG.lcm OUT.png [--gif OUT.gif] [--every-s S | --frames N]
                                 [--robot URDF] [--azimuth-deg DEG] [--elevation-deg DEG]

LOG.lcm: an LCM event log (lcm.EventLog) with EXEMPLAR_SIM_TRUTH events, e.g.
written by `exemplar-sim --log-truth LOG.lcm`. Each frame is an orthographic
view from in front of the robot (slightly from its left and above by
default): the robot's visual shapes from the URDF (spheres, cylinders, boxes)
posed by forward kinematics of the logged joint angles, the box prism from
the logged pose and outline, the table top, and each hand's contact force on
the box as an arrow (1 cm per 2 N) while it touches. Frames are `--every-s`
seconds apart (default: 8 frames over the log); --gif also writes an animation
(15 frames per second of simulated time).

On bad input it prints one line on stderr and exits with status 1.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from exemplar.formats.geometry import quat_to_matrix  # noqa: E402
from exemplar.formats.urdf import DEFAULT_URDF as DEFAULT_ROBOT, Robot  # noqa: E402,F401
from exemplar.plots import common  # noqa: E402

CHANNEL = "EXEMPLAR_SIM_TRUTH"
FORCE_SCALE = 0.005  # m of arrow per N
BOX_COLOUR = "#c8a165"
TABLE_COLOUR = "#8c7b6b"
PER_ROW = 4


# ----------------------------------------------------------------------------- the log

def read_truth(path):
    """The log's sim_truth_t messages, in time order."""
    import lcm
    from exemplar_lcm.exemplar import sim_truth_t

    p = pathlib.Path(path)
    if not p.is_file():
        raise ValueError(f"{path}: no such log file")
    try:
        log = lcm.EventLog(str(p), "r")
    except Exception as e:  # noqa: BLE001 (lcm raises plain IOError/ValueError)
        raise ValueError(f"{path}: not an LCM log ({e})") from e
    msgs = []
    for event in log:
        if event.channel == CHANNEL:
            msgs.append(sim_truth_t.decode(event.data))
    log.close()
    if not msgs:
        raise ValueError(f"{path}: no {CHANNEL} events")
    msgs.sort(key=lambda m: m.utime)
    return msgs


def box_faces(m):
    """The box prism's faces (lists of world points) from a truth message."""
    n = m.box_num_vertices
    poly = np.array([m.box_vertices[i] for i in range(n)], float)
    r, c, h = quat_to_matrix(m.box_quaternion), np.array(m.box_position, float), 0.5 * m.box_depth
    corners = [[c + r @ np.array([p[0], p[1], z]) for p in poly] for z in (-h, h)]
    faces = [corners[0][::-1], corners[1]]
    for i in range(n):
        j = (i + 1) % n
        faces.append([corners[0][i], corners[0][j], corners[1][j], corners[1][i]])
    return faces


def table_top(first):
    """Table top corners: the simulator's table (sim/src/table.hpp) around the first frame's pivot."""
    px, py = first.box_pivot[0], first.box_pivot[1]
    z = min(p[2] for f in box_faces(first) for p in f)
    return [np.array(v) for v in ((px - 0.25, py - 0.7, z), (px + 0.45, py - 0.7, z), (px + 0.45, py + 0.7, z), (px - 0.25, py + 0.7, z))]


# ----------------------------------------------------------------------------- drawing

class View:
    """Orthographic projection from a camera in front of the robot (+x), turned
    `azimuth` degrees toward its left (+y) and raised `elevation` degrees."""

    def __init__(self, azimuth, elevation):
        a, e = math.radians(azimuth), math.radians(elevation)
        self.toward_camera = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
        self.right = np.cross([0, 0, 1], self.toward_camera)
        self.right /= np.linalg.norm(self.right)
        self.up = np.cross(self.toward_camera, self.right)

    def xy(self, p):
        p = np.asarray(p, float)
        return np.array([p @ self.right, p @ self.up])

    def depth(self, p):
        return float(np.asarray(p, float) @ self.toward_camera)


def draw_frame(ax, m, robot, view, table):
    """One frame: (depth, artist-maker) items drawn far to near (painter's order)."""
    items = []
    tp = [view.xy(p) for p in table]
    items.append((-1e9, lambda: ax.add_patch(Polygon(tp, closed=True, fc=TABLE_COLOUR, ec="#5c5045", alpha=0.35, lw=0.8))))
    q = list(m.joint_position[:m.num_joints])
    for prim in robot.primitives(q):
        kind, colour = prim[0], prim[-1]
        if kind == "sphere":
            c, r = prim[1], prim[2]
            xy = view.xy(c)
            items.append((view.depth(c), lambda xy=xy, r=r, colour=colour: ax.add_patch(Circle(xy, r, fc=colour, ec="k", lw=0.4))))
        elif kind == "cylinder":
            a, b, r = prim[1], prim[2], prim[3]
            pa, pb = view.xy(a), view.xy(b)
            d = pb - pa
            n = np.array([-d[1], d[0]]) / (np.linalg.norm(d) or 1.0) * r
            quad = [pa + n, pb + n, pb - n, pa - n]
            items.append((view.depth(0.5 * (a + b)), lambda quad=quad, colour=colour: ax.add_patch(
                Polygon(quad, closed=True, fc=colour, ec="k", lw=0.4))))
        elif kind == "box":
            corners = prim[1]
            for idx in ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)):
                face = corners[list(idx)]
                normal = np.cross(face[1] - face[0], face[3] - face[0])
                if abs(normal @ view.toward_camera) < 1e-12:
                    continue
                pts = [view.xy(p) for p in face]
                items.append((view.depth(face.mean(axis=0)), lambda pts=pts, colour=colour: ax.add_patch(
                    Polygon(pts, closed=True, fc=colour, ec="k", lw=0.4))))
    for face in box_faces(m):
        pts = [view.xy(p) for p in face]
        items.append((view.depth(np.mean(face, axis=0)), lambda pts=pts: ax.add_patch(
            Polygon(pts, closed=True, fc=BOX_COLOUR, ec="#6b4f2a", lw=0.8, alpha=0.55))))
    for h in range(2):
        if m.hand_in_contact[h]:
            p = np.array(m.hand_point[3 * h:3 * h + 3], float)
            f = np.array(m.hand_force[3 * h:3 * h + 3], float) * FORCE_SCALE
            a, b = view.xy(p - f), view.xy(p)
            items.append((1e9, lambda a=a, b=b: ax.annotate("", xy=b, xytext=a, arrowprops=dict(
                arrowstyle="-|>", color="#d62728", lw=1.6, mutation_scale=10))))
    for _, make in sorted(items, key=lambda it: it[0]):
        make()


def frame_times(msgs, every, frames):
    t0, t1 = msgs[0].utime * 1e-6, msgs[-1].utime * 1e-6
    if every is None:
        n = max(1, frames)
        every = (t1 - t0) / (n - 1) if n > 1 else 1.0
    times, t = [], t0
    while t <= t1 + 1e-9 and len(times) < 48:
        times.append(t)
        t += every
    return times, every


def nearest(msgs, times):
    stamps = np.array([m.utime * 1e-6 for m in msgs])
    return [msgs[int(np.argmin(np.abs(stamps - t)))] for t in times]


def extent(msgs, robot, view, table):
    pts = [view.xy(p) for p in table]
    for m in msgs[:: max(1, len(msgs) // 60)]:
        q = list(m.joint_position[:m.num_joints])
        for prim in robot.primitives(q):
            for p in (prim[1:3] if prim[0] == "cylinder" else [prim[1]] if prim[0] == "sphere" else prim[1]):
                pts.append(view.xy(p))
        pts += [view.xy(p) for f in box_faces(m) for p in f]
    pts = np.array(pts)
    lo, hi = pts.min(axis=0) - 0.08, pts.max(axis=0) + 0.08
    return lo, hi


def setup_axes(ax, lo, hi, title):
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title, fontsize=9)


def filmstrip(msgs, robot, out, every=None, frames=8, azimuth=25.0, elevation=12.0, gif=None):
    view = View(azimuth, elevation)
    table = table_top(msgs[0])
    times, every = frame_times(msgs, every, frames)
    chosen = nearest(msgs, times)
    lo, hi = extent(msgs, robot, view, table)
    cols = min(PER_ROW, len(chosen))
    rows = math.ceil(len(chosen) / cols)
    aspect = (hi[1] - lo[1]) / (hi[0] - lo[0])
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 3.4 * aspect * rows + 0.5), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, m in zip(axes.flat, chosen):
        draw_frame(ax, m, robot, view, table)
        setup_axes(ax, lo, hi, f"t = {m.utime * 1e-6:.2f} s   θ = {math.degrees(m.box_theta):.0f}°")
    fig.suptitle(f"exemplar-sim: frames every {every:.2f} s", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    if gif:
        write_gif(msgs, robot, view, table, lo, hi, gif)
    return len(chosen)


def write_gif(msgs, robot, view, table, lo, hi, path, fps=15):
    from matplotlib.animation import FuncAnimation, PillowWriter

    t = msgs[0].utime * 1e-6
    times = [t + k / fps for k in range(int((msgs[-1].utime - msgs[0].utime) * 1e-6 * fps) + 1)]
    chosen = nearest(msgs, times)
    aspect = (hi[1] - lo[1]) / (hi[0] - lo[0])
    fig, ax = plt.subplots(figsize=(5, 5 * aspect))

    def update(i):
        ax.clear()
        m = chosen[i]
        draw_frame(ax, m, robot, view, table)
        setup_axes(ax, lo, hi, f"t = {m.utime * 1e-6:.2f} s   θ = {math.degrees(m.box_theta):.0f}°")

    FuncAnimation(fig, update, frames=len(chosen)).save(path, writer=PillowWriter(fps=fps), dpi=90)
    plt.close(fig)


# ----------------------------------------------------------------------------- command line

def parser():
    p = argparse.ArgumentParser(prog="python -m exemplar.plots.filmstrip", allow_abbrev=False, description=__doc__.split("\n\n")[0])
    p.add_argument("log", help="LCM log with EXEMPLAR_SIM_TRUTH (exemplar-sim --log-truth)")
    p.add_argument("out", help="PNG to write")
    p.add_argument("--gif", help="also write an animated GIF here")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--every-s", type=float, help="seconds between frames (the paper: 0.33 and 0.67)")
    g.add_argument("--frames", type=int, default=8, help="number of frames over the log, a count (default 8)")
    p.add_argument("--start-s", type=float, help="first frame at this log time (s of sim_truth_t.utime; default: the log's first)")
    p.add_argument("--end-s", type=float, help="last frame at or before this log time (s; default: the log's last)")
    p.add_argument("--robot", default=str(DEFAULT_ROBOT), help="the URDF the log was simulated with")
    p.add_argument("--azimuth-deg", type=float, default=25.0, help="degrees from straight in front, toward the robot's left")
    p.add_argument("--elevation-deg", type=float, default=12.0, help="degrees above the horizontal")
    return p


def draw(args):
    if args.every_s is not None and not args.every_s > 0:
        raise ValueError("--every-s must be positive")
    msgs = read_truth(args.log)
    if args.start_s is not None or args.end_s is not None:
        lo = -np.inf if args.start_s is None else args.start_s * 1e6
        hi = np.inf if args.end_s is None else args.end_s * 1e6
        msgs = [m for m in msgs if lo <= m.utime <= hi]
        if not msgs:
            raise ValueError(f"no sim_truth_t between {args.start_s} and {args.end_s} s")
    robot = Robot(args.robot)
    if msgs[0].num_joints != len(robot.actuated):
        raise ValueError(f"the log has {msgs[0].num_joints} joints, the robot {len(robot.actuated)}")
    filmstrip(msgs, robot, args.out, every=args.every_s, frames=args.frames, azimuth=args.azimuth_deg,
              elevation=args.elevation_deg, gif=args.gif)


def main(argv=None):
    return common.cli("exemplar.plots.filmstrip", parser(), draw, argv)


if __name__ == "__main__":
    sys.exit(main())
