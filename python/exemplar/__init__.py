"""Branch issue11-can only (the PY helper's python/exemplar/__init__.py wins on merge):
until the package moves from tools/exemplar to python/exemplar, exemplar.canbus lives
here and every other module still in tools/exemplar, so this package spans both.
Run with PYTHONPATH=python (ahead of the venv's .pth, which names tools/)."""
import pathlib as _pathlib

__path__.append(str(_pathlib.Path(__file__).resolve().parents[2] / "tools" / "exemplar"))
