"""The Python front door (semplan.api): docs/api.md's example runs, and ``import semplan`` stays light."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import semplan
from semplan import api
from semplan.errors import SemplanError

REPO = Path(__file__).resolve().parent.parent


def test_the_example_of_docs_api_runs_where_semplan_examples_copy_put_the_examples(tmp_path):
    (example,) = re.findall(r"```python\n(.*?)```", (REPO / "docs" / "api.md").read_text(encoding="utf-8"), re.S)
    folder = tmp_path / "examples"
    subprocess.run([sys.executable, "-m", "semplan", "examples", "copy", str(folder)], check=True, capture_output=True)
    done = subprocess.run([sys.executable, "-c", example], cwd=folder, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["done", "11", "steps"]


def test_semplan_exports_the_front_door_and_imports_it_on_first_use():
    assert semplan.__all__ == sorted(api.__all__)
    probe = ("import sys, semplan\nbefore = sorted(m for m in sys.modules if m.startswith('semplan'))\n"
             "semplan.load\nprint(before, 'semplan.api' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "['semplan', 'semplan.lazy'] True"
    listed = subprocess.run([sys.executable, "-c", "import sys, semplan; print(dir(semplan), 'semplan.api' in sys.modules)"],
                            capture_output=True, text=True, check=True).stdout
    assert all(repr(name) in listed for name in api.__all__) and listed.strip().endswith("False")  # listed, not imported
    with pytest.raises(AttributeError):
        semplan.no_such_function  # noqa: B018


@pytest.mark.parametrize("name", api.__all__)
def test_every_function_says_what_it_takes_and_returns(name):
    function = getattr(semplan, name)
    assert function.__doc__ and inspect.signature(function).return_annotation is not inspect.Signature.empty


def test_load_a_spec_and_a_slugsin_file_as_the_command_line_does(tmp_path):
    spec = semplan.load(REPO / "specs" / "beer.spec")
    assert spec.metadata["map"].endswith("house.yaml")
    slugsin = tmp_path / "beer.slugsin"
    slugsin.write_text(semplan.to_slugsin(spec), encoding="utf-8")
    assert semplan.check_realizable(semplan.load(slugsin)).realizable
    with pytest.raises(SemplanError, match="applies to .spec files"):
        semplan.load(slugsin, map=REPO / "maps" / "house.yaml")


def test_verify_reads_a_controller_file_and_finds_a_broken_one(tmp_path):
    spec = semplan.load(REPO / "specs" / "beer.spec")
    machine = semplan.extract(semplan.synthesize(spec).strategy)
    document = machine.to_json()
    written = tmp_path / "beer.json"
    written.write_text(json.dumps(document), encoding="utf-8")
    assert semplan.verify(spec, written).ok
    for state in document["states"]:  # the robot never grabs the beer: the goal is missed
        for name in list(state["values"]):
            if name == "grab_beer":
                state["values"][name] = False
    written.write_text(json.dumps(document), encoding="utf-8")
    assert not semplan.verify(spec, str(written)).ok


def test_simulate_refuses_an_unrealizable_spec_with_a_message():
    spec = semplan.load(REPO / "specs" / "unrealizable.spec")
    with pytest.raises(SemplanError, match="unrealizable"):
        semplan.simulate(spec)


def test_compile_text_finds_its_map_relative_to_the_file_name():
    text = (REPO / "specs" / "beer.spec").read_text(encoding="utf-8")
    spec = semplan.compile_text(text, str(REPO / "specs" / "beer.spec"))
    assert spec.metadata["map"] == semplan.load(REPO / "specs" / "beer.spec").metadata["map"]
