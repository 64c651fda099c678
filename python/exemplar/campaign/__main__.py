"""`python -m exemplar.campaign`: the campaign runner's entry point (cli.py)."""
from exemplar.campaign.cli import main

raise SystemExit(main())
