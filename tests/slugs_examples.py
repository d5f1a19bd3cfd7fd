"""The slugs examples in ../shared/bench as pytest parameters, skipped with a reason where absent."""

from pathlib import Path

import pytest

from semplan.logic.slugsin import read_slugsin

EXAMPLES = Path(__file__).resolve().parents[1].parent / "shared" / "bench" / "slugs-examples"


def example_params(names):
    """One parameter per file name: a function that reads the spec when the test runs."""
    marks = [] if EXAMPLES.is_dir() else [pytest.mark.skip(reason=f"benchmark data {EXAMPLES} is absent")]
    return [pytest.param(lambda n=name: read_slugsin(str(EXAMPLES / n)), id=name, marks=marks) for name in names]
