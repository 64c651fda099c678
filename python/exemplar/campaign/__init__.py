"""The campaign runner (`python -m exemplar.campaign`): N seeded random objects,
each planned and run in closed loop by `python -m exemplar.run` in its own
subprocess, on a process pool or on Ray, with a summary and plots.

Modules: `distribution` (the seeded object and scenario distribution),
`runner` (run_one(spec) -> dict and the two back-ends), `summary` (counts,
classes, text), `cli` (the command line). docs/campaign.md describes it."""
