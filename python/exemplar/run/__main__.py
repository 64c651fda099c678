"""python -m exemplar.run: the closed loop (exemplar.run.cli)."""
from exemplar.run.cli import main

raise SystemExit(main())
