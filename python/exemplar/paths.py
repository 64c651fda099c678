"""Where the repository's parts are, seen from the package (python/exemplar/ in
the repository: the package is installed editable, never copied).

BIN is where the built executables are: build/bin, or the folder named by the
environment variable EXEMPLAR_BIN_DIR (make test-sanitize points it at
build-sanitize/bin; docs/hardening.md). Everything that runs one of the
project's executables finds it here, so one variable moves them all."""
import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN_DIR_VAR = "EXEMPLAR_BIN_DIR"


def bin_dir() -> pathlib.Path:
    """build/bin, or $EXEMPLAR_BIN_DIR (relative to the repository root when relative)."""
    over = os.environ.get(BIN_DIR_VAR)
    return (ROOT / over).resolve() if over else ROOT / "build" / "bin"


BIN = bin_dir()
DATA = ROOT / "data"
