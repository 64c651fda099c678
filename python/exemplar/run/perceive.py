"""Where is the box? The vision node's box_state_t samples, averaged, turned
into the scene the planner should plan for (the box's pivot edge and tumble
plane as seen, not as the scene file expects them).

The plan's hand targets are fixed points on the box: with the box 2 cm off
its expected place, a plan for the expected place puts the hands 2 cm into or
away from it. Measured in closed loop on box-30x52 (offsets of +-2 cm along
and across the tumble direction and +-3 deg of yaw): all four corner cases
failed (slip 2.8-4.9 cm, force spikes to 229 N). Planning from the measured
pose takes about 0.1 s once the samples are in.
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from exemplar.formats.geometry import quat_to_matrix

CH_BOX = "EXEMPLAR_BOX_STATE"


class BoxObserver:
    """Collects valid box_state_t samples from an lcm.LCM (subscribe inside its namespace)."""

    def __init__(self, lc):
        from exemplar_lcm.exemplar import box_state_t

        self._t = box_state_t
        self.samples: list = []
        lc.subscribe(CH_BOX, self._on)

    def _on(self, channel, data):
        m = self._t.decode(data)
        if m.valid:
            self.samples.append(m)


def measured_scene(scene: dict, samples) -> tuple[dict, dict]:
    """The scene with its pivot and tumble plane where the samples put the box
    (at rest: its body x axis is the tumble plane's x). Returns (scene, offsets)
    with offsets the measured change: along plane_x, across (along the axis),
    up (m), yaw (rad)."""
    if not samples:
        raise ValueError("no valid box_state_t samples to measure the box from")
    up = np.array(scene["up"], float)
    up /= np.linalg.norm(up)
    p = np.mean([m.position for m in samples], axis=0)
    x = np.mean([quat_to_matrix(m.quaternion)[:, 0] for m in samples], axis=0)
    x -= x.dot(up) * up
    x /= np.linalg.norm(x)
    x0 = np.array(scene["plane_x"], float)
    x0 /= np.linalg.norm(x0)
    axis0 = np.cross(x0, up)
    d = p - np.array(scene["pivot"], float)
    yaw = math.atan2(np.cross(x0, x).dot(up), x0.dot(x))
    out = dict(scene)
    # The box stands on the table: its height is the table's, whatever the noise says.
    out["pivot"] = [float(v) for v in p - d.dot(up) * up]
    out["plane_x"] = [float(v) for v in x]
    out["axis"] = [float(v) for v in np.cross(x, up)]
    out["comment"] = (f"{scene.get('comment', '')} [measured: the box as vision saw it, {len(samples)} samples]").strip()
    offsets = {"along": float(d.dot(x0)), "across": float(d.dot(axis0)), "up": float(d.dot(up)), "yaw": yaw,
               "samples": len(samples)}
    return out, offsets


def write_measured_scene(scene_path, samples, out_path) -> dict:
    scene = json.loads(pathlib.Path(scene_path).read_text())
    measured, offsets = measured_scene(scene, samples)
    pathlib.Path(out_path).write_text(json.dumps(measured, indent=1) + "\n")
    return offsets
