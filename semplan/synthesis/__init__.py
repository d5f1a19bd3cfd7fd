"""GR(1) synthesis: BDD encoding, the fixpoints, strategies, controllers and the verifier."""
