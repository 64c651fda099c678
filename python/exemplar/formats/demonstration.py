"""The demonstration file (docs/demonstration-format.md) as the host runtime
reads it: its contacts, which hand each is (0 right, 1 left, the order of
sim_truth_t's hand arrays) and when each is active, relative to the start of
the demonstrated trajectory (the plan's time 0)."""
from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass

HANDS = ("right", "left")  # sim_truth_t hand index order


@dataclass(frozen=True)
class Contact:
    name: str
    hand: int                      # 0 right, 1 left
    active: tuple[float, float]    # s, from the trajectory's start
    active_at_start: bool


def read(path) -> dict:
    return json.loads(pathlib.Path(path).read_text())


def contacts(demo: dict) -> list[Contact]:
    t0 = demo["trajectory"]["t"][0]
    return [Contact(c["name"], HANDS.index(c["hand"]) if c["hand"] in HANDS else 1,
                    (c["active"][0] - t0, c["active"][1] - t0), c["active"][0] <= t0) for c in demo["contacts"]]
