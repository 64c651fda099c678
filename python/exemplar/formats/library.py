"""A strategy library (docs/strategy-library.md) as the host runtime reads it,
mirroring the planner's reader (planner/src/library.cpp): a library.json
({"format": "exemplar-library", "version": 1, "strategies": [{"name",
"demonstration" (relative to library.json), "description"}]}), a folder (its
library.json, or else every "exemplar-demonstration" *.json in it), a plain
demonstration file (a library of one) or several demonstration files.
LibraryError names the file, then the field."""
from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass, field

LIBRARY_FORMAT = "exemplar-library"
DEMO_FORMAT = "exemplar-demonstration"
DEFAULT_HALF_DIAGONAL_M = 0.27
DEFAULT_DEMO_MU_HAND = 0.5  # a demonstration without "mu_hand" (docs/demonstration-format.md)


class LibraryError(ValueError):
    """A library or one of its demonstrations cannot be read; the message names the file and field."""


@dataclass(frozen=True)
class Strategy:
    name: str
    demonstration: pathlib.Path  # absolute
    description: str = ""


@dataclass(frozen=True)
class Library:
    source: str
    strategies: tuple[Strategy, ...]
    description: str = ""
    reference_half_diagonal_m: float = DEFAULT_HALF_DIAGONAL_M
    single_demonstration: bool = False
    # library.json's "target_mu_hand"; None: the first strategy's demonstration's (target_mu_hand()).
    stated_target_mu_hand: float | None = None
    names: tuple[str, ...] = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "names", tuple(s.name for s in self.strategies))

    def target_mu_hand(self) -> float:
        """The hand friction every strategy plans with for a target that gives none (the planner's
        Library::target_mu_hand): the library's "target_mu_hand", else its first demonstration's."""
        if self.stated_target_mu_hand is not None:
            return self.stated_target_mu_hand
        return float(_load(self.strategies[0].demonstration).get("mu_hand", DEFAULT_DEMO_MU_HAND))

    def strategy(self, name: str) -> Strategy:
        for s in self.strategies:
            if s.name == name:
                return s
        raise KeyError(name)


def _load(path: pathlib.Path, where: str = "") -> dict:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise LibraryError(f"{where}{path}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise LibraryError(f"{where}{path}: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    return doc


def _format(doc) -> str:
    return doc.get("format", "") if isinstance(doc, dict) and isinstance(doc.get("format"), str) else ""


def _demonstration(path: pathlib.Path, where: str = "") -> Strategy:
    doc = _load(path, where)
    if _format(doc) != DEMO_FORMAT:
        raise LibraryError(f"{where}{path}: format: expected \"{DEMO_FORMAT}\"")
    desc = doc.get("description") if isinstance(doc.get("description"), str) else ""
    return Strategy(path.stem, path.resolve(), desc)


def _library_file(path: pathlib.Path, doc) -> Library:
    def fail(fld, what):
        raise LibraryError(f"{path}: {fld}: {what}")

    if not isinstance(doc, dict):
        fail("top level", "expected an object")
    if _format(doc) != LIBRARY_FORMAT:
        fail("format", f"expected \"{LIBRARY_FORMAT}\"")
    if doc.get("version") != 1:
        fail("version", "unsupported version (this reader reads version 1)")
    size = doc.get("reference_half_diagonal_m", DEFAULT_HALF_DIAGONAL_M)
    if isinstance(size, bool) or not isinstance(size, (int, float)) or not size > 0:
        fail("reference_half_diagonal_m", "must be a number > 0")
    mu = doc.get("target_mu_hand")
    if mu is not None and (isinstance(mu, bool) or not isinstance(mu, (int, float)) or not mu >= 0):
        fail("target_mu_hand", "must be a number >= 0")
    items = doc.get("strategies")
    if not isinstance(items, list):
        fail("strategies", "missing" if items is None else "expected a list")
    if not items:
        fail("strategies", "a library needs at least one strategy")
    seen, out = set(), []
    for i, item in enumerate(items):
        at = f"strategies[{i}]"
        if not isinstance(item, dict):
            fail(at, "expected an object")
        name = item.get("name")
        if not isinstance(name, str):
            fail(f"{at}.name", "missing" if name is None else "expected a string")
        if not name:
            fail(f"{at}.name", "must not be empty")
        if name in seen:
            fail(f"{at}.name", f"duplicate strategy name '{name}'")
        seen.add(name)
        rel = item.get("demonstration")
        if not isinstance(rel, str):
            fail(f"{at}.demonstration", "missing" if rel is None else "expected a string")
        demo = (path.parent / rel).resolve()
        try:
            s = _demonstration(demo)
        except LibraryError as e:
            fail(f"{at}.demonstration", f"{rel}: {str(e).split(': ', 1)[-1]}")
        desc = item.get("description", "")
        out.append(Strategy(name, s.demonstration, desc if isinstance(desc, str) else ""))
    desc = doc.get("description", "")
    return Library(str(path.resolve()), tuple(out), desc if isinstance(desc, str) else "", float(size),
                   stated_target_mu_hand=None if mu is None else float(mu))


def _folder(path: pathlib.Path) -> Library:
    lib_json = path / "library.json"
    if lib_json.exists():
        return _library_file(lib_json, _load(lib_json))
    out = []
    for f in sorted(path.glob("*.json")):
        if _format(_load(f)) == DEMO_FORMAT:
            out.append(_demonstration(f))
    if not out:
        raise LibraryError(f"{path}: no library.json and no \"{DEMO_FORMAT}\" *.json in this folder")
    return Library(str(path.resolve()), tuple(out))


def read(paths) -> Library:
    """The library at `paths`: one path (str or Path) or a list of them."""
    if isinstance(paths, (str, pathlib.Path)):
        paths = [paths]
    paths = [pathlib.Path(p) for p in paths]
    if not paths:
        raise LibraryError("no demonstration or library given")
    if len(paths) == 1:
        p = paths[0]
        if p.is_dir():
            return _folder(p)
        doc = _load(p)
        if _format(doc) == LIBRARY_FORMAT:
            return _library_file(p, doc)
        return Library(str(p.resolve()), (_demonstration(p),), single_demonstration=True)
    out, seen = [], set()
    for p in paths:
        if p.is_dir():
            raise LibraryError(f"{p}: a folder among several files: give one library, or demonstration files")
        if _format(_load(p)) == LIBRARY_FORMAT:
            raise LibraryError(f"{p}: a library among several files: give several demonstration files, or one library")
        s = _demonstration(p)
        if s.name in seen:
            raise LibraryError(f"{p}: duplicate strategy name '{s.name}' (the file's name)")
        seen.add(s.name)
        out.append(s)
    return Library(" ".join(str(p.resolve()) for p in paths), tuple(out))


def chosen_demonstration(summary: dict, fallback) -> pathlib.Path:
    """The demonstration of the strategy a plan was made with (its summary.json's
    "strategy"), or `fallback` for a summary from before libraries."""
    s = summary.get("strategy") if isinstance(summary, dict) else None
    if isinstance(s, dict) and isinstance(s.get("demonstration"), str):
        return pathlib.Path(s["demonstration"])
    return pathlib.Path(fallback)
