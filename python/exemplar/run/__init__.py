"""The closed loop: one sequence (sequence.py) over a link to the firmware and
the simulator (link.py: the interface; lcm_link.py and can_link.py: the two
bridges), with its planning (planning.py), perception (perceive.py) and
verdict (judge.py, success.py); trials and the bench run it many times.

    python -m exemplar.run DEMO.json TARGET.json [--transport can] ...   (cli.py)
"""
