"""The verbs that have a built-in primitive, as names only.

The command line reports actions without a primitive (``check syntax``,
``compile``) before anything is simulated; importing the primitives to learn
their names would load numpy, shapely and the planner for a syntax check.
A test keeps this list equal to the registry's built-ins.
"""

BUILT_IN_VERBS = frozenset({"move", "open", "close", "grab", "drop", "put", "find", "clean", "stay"})
