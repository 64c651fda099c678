"""Where the repository's parts are, seen from the package (python/exemplar/ in
the repository: the package is installed editable, never copied)."""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "build" / "bin"
DATA = ROOT / "data"
