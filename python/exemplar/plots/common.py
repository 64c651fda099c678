"""What the plotting modules share: the command-line shell (parse, draw with
warnings silenced, any failure as exit 1 and one line on stderr), the checked
readers of their JSON input (InputError names the offending field), number
formatting and the contact colours."""
from __future__ import annotations

import json
import math
import sys
import warnings

import numpy as np

CONTACT_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"]
GROUND_COLOUR = "#8c6d46"


class InputError(ValueError):
    """The JSON does not have the shape the plotter needs."""


# ----------------------------------------------------------------------------- input

def num(v, where):
    """A JSON number, or one of the strings "+inf", "-inf", "inf", "nan"."""
    if isinstance(v, bool):
        raise InputError(f"{where}: expected a number, got {v!r}")
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, str):
        s = v.strip().lower()
        if s in ("+inf", "inf", "infinity", "+infinity"):
            return math.inf
        if s in ("-inf", "-infinity"):
            return -math.inf
        if s == "nan":
            return math.nan
    raise InputError(f"{where}: expected a number, got {v!r}")


def opt_num(v, where):
    return None if v is None else num(v, where)


def req(d, key, where):
    if not isinstance(d, dict):
        raise InputError(f"{where}: expected an object, got {type(d).__name__}")
    if key not in d:
        raise InputError(f"{where}.{key}: missing" if where else f"{key}: missing")
    return d[key]


def vec(v, where, n=2):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise InputError(f"{where}: expected a list of {n} numbers, got {v!r}")
    return np.array([num(x, f"{where}[{k}]") for k, x in enumerate(v)])


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    except OSError as e:
        raise InputError(f"{path}: {e.strerror}") from None


# ----------------------------------------------------------------------------- drawing helpers

def colour(i):
    return CONTACT_COLOURS[i % len(CONTACT_COLOURS)]


def fmt_num(v, digits=3):
    if v is None:
        return "n/a"
    if math.isinf(v):
        return "+\u221e" if v > 0 else "\u2212\u221e"
    if math.isnan(v):
        return "nan"
    return f"{v:.{digits}g}"


# ----------------------------------------------------------------------------- the command line

def cli(prog: str, parser, draw, argv=None) -> int:
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            draw(args)
    except Exception as e:  # one line on stderr, whatever went wrong
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 1
    return 0
