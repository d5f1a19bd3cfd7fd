"""``python -m semplan`` runs the command line (editors start ``python -m semplan lsp``)."""

from semplan.cli import main

if __name__ == "__main__":  # not when a spawned child process re-imports the main module
    main()
