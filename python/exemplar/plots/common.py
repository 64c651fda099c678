"""The command-line shell shared by the plotting modules: parse, draw with
warnings silenced, and turn any failure into exit 1 and one line on stderr."""
from __future__ import annotations

import sys
import warnings


def run(prog: str, parser, draw, argv=None) -> int:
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
