"""GR(1) formulas: the typed intermediate form between the spec compiler and the solver."""
