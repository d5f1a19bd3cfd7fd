"""``semplan fmt``: canonical, idempotent, comment-keeping, and meaning-preserving.

Every shipped spec and a deliberately messy one are formatted twice; the
second pass must change nothing, the comments must survive in order, and the
formatted text must compile to the same GR(1) formulas as the original. A
property test scrambles the layout of canonical specs (spaces, tabs, keyword
case, blank lines, indentation) and expects the formatter to undo it exactly.
"""

from __future__ import annotations

import json
import random
from dataclasses import replace
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.logic.gr1 import PARTS
from semplan.spec import compile_text
from semplan.spec.format import format_text, layout
from semplan.spec.parser import CONTENT_TOKENS

ROOT = Path(__file__).resolve().parents[1]
HOUSE = ROOT / "maps" / "house.yaml"

MESSY = f"""

# fetch a beer, written carelessly
MAP "{HOUSE}"     # the map, with a "#" in a comment
Sensors   person_in_kitchen ,person_in_bedroom
ACTIONS grab beer,open fridge_door
robot variable mode : idle,busy
  environment variable battery: 0 .. 5 # battery level



    If   The Robot is in kitchen  Then   do grab beer.   # grab it
Always not (in bedroom  And  next( in kitchen ))
infinitely often,battery>=3
    #    an indented comment
assume infinitely often  not person_in_kitchen
Visit each of ( kitchen,bedroom )
#trailing comment


"""


def shipped_specs() -> list:
    found = sorted((ROOT / "specs").glob("*.spec"))
    if not found:
        return [pytest.param(None, marks=pytest.mark.skip(reason="no specs/*.spec in this checkout"))]
    return [pytest.param(p, id=p.name) for p in found]


def formulas(text: str, filename: str) -> dict:
    spec = compile_text(text, filename)
    parts = {part: [clause.formula for clause in spec.part(part)] for part in PARTS}
    parts["variables"] = [replace(v, origin=None) for v in spec.variables]  # spans move, meanings must not
    return parts


def comments(text: str) -> list[str]:
    source = layout(text)
    return [source.comments[line] for line in sorted(source.comments)]


def check_round_trip(text: str, filename: str) -> str:
    once = format_text(text, filename)
    assert format_text(once, filename) == once
    assert comments(once) == comments(text)
    assert formulas(once, filename) == formulas(text, filename)
    return once


@pytest.mark.parametrize("path", shipped_specs())
def test_shipped_spec_round_trips(path: Path) -> None:
    check_round_trip(path.read_text(encoding="utf-8"), str(path))


def test_messy_spec_becomes_canonical(tmp_path: Path) -> None:
    path = tmp_path / "messy.spec"
    formatted = check_round_trip(MESSY, str(path))
    assert formatted == (
        "# fetch a beer, written carelessly\n"
        f'map "{HOUSE}"  # the map, with a "#" in a comment\n'
        "sensors person_in_kitchen, person_in_bedroom\n"
        "actions grab beer, open fridge_door\n"
        "robot variable mode: idle, busy\n"
        "environment variable battery: 0..5  # battery level\n"
        "\n"
        "if the robot is in kitchen then do grab beer.  # grab it\n"
        "always not (in bedroom and next (in kitchen))\n"
        "infinitely often, battery >= 3\n"
        "#    an indented comment\n"
        "assume infinitely often not person_in_kitchen\n"
        "visit each of (kitchen, bedroom)\n"
        "#trailing comment\n"
    )


#: the group forms: 'all' (every member at once, with 'are'), 'each', 'any', and 'assume when'
QUANTIFIED = f"""MAP "{HOUSE}"
SENSOR night
ACTIONS open each door ,close EACH DOOR
When night,  ALL Doors ARE closed
Assume When night , all doors are not Open
when night,close all doors
infinitely often The Robot opens All Doors
ASSUME always not(All Objects In kitchen Are In bedroom)
Assume if night then never (any door is open and each door is not closed)
"""


def test_group_forms_round_trip(tmp_path: Path) -> None:
    formatted = check_round_trip(QUANTIFIED, str(tmp_path / "quantified.spec"))
    assert formatted.splitlines()[3:] == [
        "when night, all doors are closed",
        "assume when night, all doors are not open",
        "when night, close all doors",
        "infinitely often the robot opens all doors",
        "assume always not (all objects in kitchen are in bedroom)",
        "assume if night then never (any door is open and each door is not closed)",
    ]


def test_names_keep_their_case_where_keywords_lose_it() -> None:
    text = "regions Open, Kitchen\nSENSOR Never\nALWAYS Never Or In Kitchen\n"
    assert format_text(text) == "regions Open, Kitchen\nsensor Never\nalways Never or in Kitchen\n"


def test_empty_and_comment_only_files() -> None:
    assert format_text("") == ""
    assert format_text("\n\n  \n") == ""
    assert format_text("  # only a comment   \n\n\n# and another") == "# only a comment\n\n# and another\n"


def test_syntax_error_is_positioned() -> None:
    with pytest.raises(SemplanError) as caught:
        format_text("always in kitchen\nif in kitchen then\n", "broken.spec")
    span = caught.value.diagnostics[0].span
    assert (span.file, span.line) == ("broken.spec", 2)


# ---- property: any layout of a canonical spec formats back to it -------------


def scramble(canonical: str, rng: random.Random) -> str:
    """The same tokens and comments with random spacing, keyword case, indentation and blank lines."""
    source = layout(canonical)
    statements = dict(source.statements)
    out: list[str] = []
    for number, line in enumerate(canonical.splitlines(), start=1):
        if number in statements:
            pieces = []
            for token in statements[number]:
                word = str(token)
                if token.type not in CONTENT_TOKENS:
                    word = "".join(c.upper() if rng.random() < 0.5 else c for c in word)
                pieces.append(word)
            gaps = [rng.choice(["", " ", "  ", "\t", " \t "]) for _ in pieces]
            text = pieces[0]
            for previous, word, gap in zip(pieces, pieces[1:], gaps):
                # two words (or a word and a number) need at least one blank between them
                needs_blank = (previous[-1].isalnum() or previous[-1] in '_"') and (word[0].isalnum() or word[0] in '_-"')
                text += ((gap or " ") if needs_blank else gap) + word
            comment = source.comments.get(number)
            line = rng.choice(["", " ", "\t"]) + text + (rng.choice([" ", "   ", "\t"]) + comment if comment else "")
        elif line:
            line = rng.choice(["", "  "]) + line
        out.append(line)
        if not line and rng.random() < 0.5:  # a blank line may become a run of them
            out.extend(rng.choice(["", "   ", "\t"]) for _ in range(rng.randint(1, 3)))
    return rng.choice(["", "\n", "\n \n"]) + "\n".join(out) + rng.choice(["", "\n", "\n\n\n"])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), which=st.sampled_from(["messy", "quantified", "shipped"]))
def test_scrambled_layout_formats_back(seed: int, which: str) -> None:
    rng = random.Random(seed)
    shipped = sorted((ROOT / "specs").glob("*.spec"))
    if which == "shipped" and shipped:
        canonical = format_text(rng.choice(shipped).read_text(encoding="utf-8"))
    else:
        canonical = format_text(QUANTIFIED if which == "quantified" else MESSY)
    assert format_text(scramble(canonical, rng)) == canonical


# ---- the command ----------------------------------------------------------


def run_fmt(*args: str):
    result = CliRunner().invoke(main, ["fmt", *args])
    assert not isinstance(result.exception, Exception) or isinstance(result.exception, SystemExit), result.exception
    return result


def test_check_exits_1_and_writes_nothing_then_fmt_writes(tmp_path: Path) -> None:
    path = tmp_path / "messy.spec"
    path.write_text(MESSY, encoding="utf-8")
    checked = run_fmt("--check", str(path))
    assert checked.exit_code == 1, checked.output
    assert path.read_text(encoding="utf-8") == MESSY
    diffed = run_fmt("--diff", str(path))
    assert diffed.exit_code == 0 and "+if the robot is in kitchen then do grab beer." in diffed.output
    assert path.read_text(encoding="utf-8") == MESSY
    written = run_fmt("--json", str(path))
    assert written.exit_code == 0, written.output
    assert json.loads(written.output)["files"] == [{"file": str(path), "changed": True, "written": True}]
    assert path.read_text(encoding="utf-8") == format_text(MESSY)
    stamp = path.stat().st_mtime_ns
    again = run_fmt("--check", "--json", str(path))
    assert again.exit_code == 0 and json.loads(again.output)["ok"] is True
    assert run_fmt(str(path)).exit_code == 0
    assert path.stat().st_mtime_ns == stamp  # unchanged files are not rewritten


def test_syntax_error_exits_2_and_leaves_every_file_alone(tmp_path: Path) -> None:
    good, bad = tmp_path / "good.spec", tmp_path / "bad.spec"
    good.write_text("REGIONS a, b\n", encoding="utf-8")
    bad.write_text("regions a\nalways (in a\n", encoding="utf-8")
    result = run_fmt(str(good), str(bad))
    assert result.exit_code == 2
    assert f"{bad}:2:" in result.stderr and "Traceback" not in result.stderr
    assert good.read_text(encoding="utf-8") == "REGIONS a, b\n"
