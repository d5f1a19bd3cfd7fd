"""``python -m semplan`` runs the command line (editors start ``python -m semplan lsp``)."""

from semplan.cli import main

main()
