"""The semplan language server: diagnostics, completion, hover and definitions for ``.spec`` files.

:mod:`semplan.lsp.analysis` answers the questions on plain text and paths (so it
is testable without an editor); :mod:`semplan.lsp.server` wires it to pygls.
"""
