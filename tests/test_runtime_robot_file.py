"""Robot files under the input rules: `map:` reads only floorplans and quotes them as a spec's map line does;
handler modules are found beside the file, and nothing of the load stays on sys.path."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.runtime.config import parse_robot

ROOT = Path(__file__).resolve().parents[1]
SECRET = "API_KEY: SECRETVALUE\n"


def robot_text(map_line: str, module: str = "toyrobot") -> str:
    return f"format: 1\nname: toy\n{map_line}pose: {module}:pose\n"


@pytest.fixture
def project(tmp_path):
    """robots/ beside files it must not quote, and a maps/ folder with a broken floorplan."""
    for name in ("shadow", ".env", "stolen.yaml"):
        (tmp_path / name).write_text(SECRET, encoding="utf-8")
    (tmp_path / "maps").mkdir()
    broken = (ROOT / "maps" / "house.yaml").read_text(encoding="utf-8").replace("box: [0, 4, 4, 8]", "box: [0, 4, 4]")
    (tmp_path / "maps" / "broken.yaml").write_text(broken, encoding="utf-8")
    (tmp_path / "robots").mkdir()
    return tmp_path / "robots"


def load(project: Path, map_line: str):
    path = project / "robot.yaml"
    text = robot_text(map_line)
    path.write_text(text, encoding="utf-8")
    return parse_robot(text, str(path))


@pytest.mark.parametrize("written", ["../shadow", "../.env", "/etc/shadow"])
def test_a_robot_map_that_is_no_yaml_file_is_never_read(project, written):
    with pytest.raises(SemplanError) as caught:
        load(project, f"map: {written}\n")
    message = str(caught.value)
    assert f"robot.yaml:3:6: error: cannot use the map '{written}': expected a floorplan, a .yaml or .yml file" in message
    assert "SECRET" not in message and "API_KEY" not in message and "root:" not in message


def test_a_yaml_file_outside_the_robot_folder_that_is_no_floorplan_is_not_quoted(project):
    config = load(project, "map: ../stolen.yaml\n")
    with pytest.raises(SemplanError) as caught:
        config.floorplan()
    message = json.dumps([d.to_json() for d in caught.value.diagnostics])
    assert "is outside" in message and "SECRET" not in message and "API_KEY" not in message


def test_a_broken_floorplan_beside_the_robot_folder_is_quoted(project):
    """The shipped layout (robots/ and ../maps/): a mistake in the map is shown with its message."""
    config = load(project, "map: ../maps/broken.yaml\n")
    with pytest.raises(SemplanError) as caught:
        config.floorplan()
    rendered = str(caught.value)
    assert "broken.yaml:" in rendered and "box: [0, 4, 4]" in rendered and "is outside" not in rendered


def test_run_refuses_a_robot_map_that_is_no_yaml_file_without_quoting_it(project):
    robot = project / "robot.yaml"
    robot.write_text(robot_text("map: ../.env\n"), encoding="utf-8")
    result = CliRunner().invoke(main, ["run", str(ROOT / "specs" / "beer.spec"), "--robot", str(robot), "--json"])
    assert result.exit_code == 2, result.output
    assert "expected a floorplan" in result.output and "API_KEY" not in result.output


def test_handler_modules_are_found_beside_the_robot_file_and_the_path_is_restored(tmp_path):
    (tmp_path / "beside_robot_handlers.py").write_text(
        "import sys\nsys.path.append('/added/by/the/handler')\ndef pose():\n    return (1.0, 2.0, 'kitchen')\n",
        encoding="utf-8")
    path = tmp_path / "robot.yaml"
    text = robot_text("", "beside_robot_handlers")
    path.write_text(text, encoding="utf-8")
    before = list(sys.path)
    try:
        config = parse_robot(text, str(path))
    finally:
        sys.modules.pop("beside_robot_handlers", None)
    assert config.pose.function() == (1.0, 2.0, "kitchen")
    assert sys.path == before


def test_the_path_is_restored_when_a_handler_module_cannot_be_imported(tmp_path):
    path = tmp_path / "robot.yaml"
    text = robot_text("", "no_such_module_anywhere")
    before = list(sys.path)
    with pytest.raises(SemplanError, match="cannot import module 'no_such_module_anywhere'"):
        parse_robot(text, str(path))
    assert sys.path == before


def test_run_help_says_a_robot_file_is_code():
    result = CliRunner().invoke(main, ["run", "--help"])
    assert "only run robot files you trust" in " ".join(result.output.split())
