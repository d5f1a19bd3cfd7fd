"""The spec language: parse ``.spec`` files and compile them to GR(1).

``compile_file`` is what the CLI and the other stages call; ``parse_file``
gives the syntax tree with spans (for a formatter or a language server).
The language is described in docs/language.md.
"""

from semplan.spec.compiler import compile_file, compile_text
from semplan.spec.parser import parse_file, parse_text

__all__ = ["compile_file", "compile_text", "parse_file", "parse_text"]
