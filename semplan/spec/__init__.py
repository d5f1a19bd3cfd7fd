"""The spec language: parse ``.spec`` files and compile them to GR(1).

``compile_file`` is what the CLI and the other stages call; ``parse_file``
gives the syntax tree with spans (for a formatter or a language server).
The language is described in docs/language.md. The compiler (which loads maps,
with shapely) is imported on first use, so the formatter does not pay for it.
"""

from semplan.lazy import lazy_exports

_HOME = {
    "binding_notes": "compiler", "compile_file": "compiler", "compile_text": "compiler", "parse_file": "parser",
    "parse_text": "parser",
}

__all__ = sorted(_HOME)

__getattr__ = lazy_exports(__name__, _HOME)
