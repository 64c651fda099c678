"""`python -m exemplar.campaign`: the campaign runner's entry point (cli.py)."""
from exemplar.campaign.cli import main

if __name__ == "__main__":  # imported (e.g. by tests/python/test_package.py), it runs nothing
    raise SystemExit(main())
