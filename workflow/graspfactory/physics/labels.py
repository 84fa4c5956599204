"""The evaluator's failure reasons, in code order (stored as uint8 codes; never reorder).

Kept apart from the simulator so that readers of the labels need not import SAPIEN.
"""

FAILURES = ("none", "initial_collision", "no_contact", "lost", "slipped", "unstable")
