"""Parametric industrial parts: twelve families, one per kind of the paper's test objects.

``families`` holds each family's builder, design space (ranges with their basis) and rules, and
the thirteen default objects as members of their families; ``make`` draws designs and variants by
seed and writes them as STL files with a manifest (``graspfactory make-parts``); ``space`` is how a
quantity is drawn; ``csg`` the solid-modelling primitives. See docs/parts.md.

This module imports nothing heavy: the command line reads its constants at every start.
"""

#: the families, in the order make-parts writes them (``families.FAMILIES`` has these keys)
FAMILY_NAMES = ("plate", "bracket", "wheel", "bearing", "nut", "bolt", "screw", "shaft", "joint", "strut", "hanger",
                "base")
#: variants per design (make-parts' default): the near-copies one group holds
VARIANTS = 4
