"""One module per command family; each defines ``register(main, check)``."""
