"""Files at the edges (issue 9, items 1, 2, 4-6 and 8): special files, OS errors, signals, fmt, deep nesting."""

from __future__ import annotations

import json
import os
import shutil
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError, read_user_file

ROOT = Path(__file__).resolve().parents[1]
TINY = "sensor s\naction beep\nif s then beep\n"


@pytest.fixture
def house(tmp_path):
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    shutil.copytree(ROOT / "maps", tmp_path / "maps")
    return tmp_path


@pytest.fixture
def tiny(tmp_path):
    spec = tmp_path / "tiny.spec"
    spec.write_text(TINY, encoding="utf-8")
    return spec


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def semplan(*args, **kwargs):
    """A whole process, where the file descriptors are real (CliRunner replaces stdout)."""
    code = "from semplan.cli import main; main()"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, **kwargs)


def one_line_error(result) -> str:
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    return lines[0]


# ---- item 1: outputs that are not regular files


def device(tmp_path: Path, name: str, major: int, minor: int) -> Path:
    """A character device to write to: our own node when root may make one, else the system's (then safe).

    A regression must not replace the machine's /dev/null: as root that is
    possible, so root tests a node of its own in ``tmp_path``.
    """
    if os.geteuid() != 0:
        return Path("/dev") / name
    node = tmp_path / name
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(major, minor))
    return node


def stdout_link(tmp_path: Path) -> Path:
    """What /dev/stdout is: a symlink to the process's file descriptor 1 (our own one when root)."""
    if os.geteuid() != 0:
        return Path("/dev/stdout")
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")
    return link


@pytest.mark.parametrize("kind", ["null", "stdout"])
def test_an_output_on_a_device_is_written_through_not_replaced(tiny, tmp_path, kind):
    target = device(tmp_path, "null", 1, 3) if kind == "null" else stdout_link(tmp_path)
    before = os.lstat(target)
    result = semplan("compile", tiny, "-o", target)
    assert result.returncode == 0, result.stderr
    after = os.lstat(target)
    assert (stat.S_IFMT(after.st_mode), after.st_ino) == (stat.S_IFMT(before.st_mode), before.st_ino)
    if kind == "stdout":
        assert '"format": "semplan-gr1"' in result.stdout


def test_a_full_device_is_an_input_error_in_one_line(tiny, tmp_path):
    full = device(tmp_path, "full", 1, 7)
    result = semplan("compile", tiny, "-o", full)
    assert result.returncode == 2
    assert "No space left" in one_line_error(result)
    assert stat.S_ISCHR(os.lstat(full).st_mode)


def test_dash_is_standard_output_for_synth(house):
    result = semplan("synth", house / "specs" / "beer.spec", "-o", "-", cwd=house)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["format"] == "semplan-symbolic-controller"  # -o's default format
    assert "realizable" in result.stderr
    assert not (house / "-").exists()


def test_an_output_naming_standard_output_shares_it_with_the_report(house, tmp_path):
    """``-o /dev/stdout > out.txt``: the controller was reopened at offset 0 and the report wrote over it."""
    captured = tmp_path / "out.txt"
    with open(captured, "w") as out:
        done = subprocess.run(
            [sys.executable, "-c", "from semplan.cli import main; main()", "synth", str(house / "specs" / "beer.spec"),
             "-o", str(stdout_link(tmp_path))], stdout=out, stderr=subprocess.PIPE, text=True,
        )
    assert done.returncode == 0, done.stderr
    assert json.loads(captured.read_text(encoding="utf-8"))["format"] == "semplan-symbolic-controller"
    assert "realizable" in done.stderr


def test_dash_and_json_both_on_stdout_is_refused(house):
    result = run("synth", house / "specs" / "beer.spec", "-o", "-", "--json")
    assert result.exit_code == 2
    assert "both write to standard output" in result.output


def test_a_fifo_without_a_reader_is_an_error_not_a_hang(tiny, tmp_path):
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    result = semplan("compile", tiny, "-o", fifo, timeout=60)
    assert result.returncode == 2
    assert "no process reads" in one_line_error(result)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_directory_is_not_an_output(tiny, tmp_path):
    result = run("compile", tiny, "-o", tmp_path)
    assert result.exit_code == 2
    assert "is a directory" in result.output


# ---- item 2: special input files


@pytest.mark.parametrize("command", [
    ["check", "map", "{device}"],
    ["check", "realizability", "{device}"],
    ["check", "controller", "{spec}", "{device}"],
    ["simulate", "{spec}", "--scenario", "{device}"],
])
def test_devices_are_refused_before_a_byte_is_read(house, tmp_path, command):
    """/dev/zero grew to a MemoryError; the test uses a null device, so a regression cannot exhaust memory."""
    null = device(tmp_path, "null", 1, 3)
    args = [a.format(spec=house / "specs" / "beer.spec", device=null) for a in command]
    result = semplan(*args, timeout=120)
    assert result.returncode == 2
    assert "character device, not a regular file" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_spec_symlinked_to_a_device_is_refused(tmp_path):
    link = tmp_path / "zero.spec"
    link.symlink_to(device(tmp_path, "null", 1, 3))
    result = semplan("check", "syntax", link, timeout=60)
    assert result.returncode == 2
    assert "not a regular file" in one_line_error(result)


def test_a_fifo_map_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "map.yaml"
    os.mkfifo(fifo)
    result = semplan("check", "map", fifo, timeout=60)
    assert result.returncode == 2
    assert "FIFO" in one_line_error(result)


def test_input_size_is_capped_and_the_cap_can_be_raised(tmp_path, monkeypatch):
    big = tmp_path / "big.spec"
    big.write_text(TINY + "# padding\n" * 120_000, encoding="utf-8")  # ~1.3 MB
    monkeypatch.setenv("SEMPLAN_MAX_INPUT_MB", "1")
    with pytest.raises(SemplanError, match="larger than the limit of 1 MB"):
        read_user_file(big)
    result = semplan("--max-input-mb", "1", "check", "syntax", big)
    assert result.returncode == 2 and "--max-input-mb" in result.stderr
    assert semplan("--max-input-mb", "2", "check", "syntax", big).returncode == 0


# ---- item 4: OS errors


def test_a_read_only_output_folder_is_one_line(tiny, tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        result = semplan("compile", tiny, "-o", folder / "x.json")
    finally:
        folder.chmod(0o700)
    assert result.returncode == 2
    assert "Permission denied" in one_line_error(result)


@pytest.mark.parametrize("output", ["{tiny}/x.json", "/proc/semplan-test/x.json", "/proc/x.json", "{long}.json"])
def test_unwritable_outputs_are_one_line_errors(tiny, output):
    named = output.format(tiny=tiny, long="n" * 300)
    result = semplan("compile", tiny, "-o", named)
    assert result.returncode == 2
    one_line_error(result)


@pytest.mark.parametrize("command", [["compile", "{tiny}"], ["check", "syntax", "{tiny}", "--json"], ["--help"]])
def test_standard_output_on_a_full_device_is_one_line(tiny, command):
    args = [a.format(tiny=tiny) for a in command]
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-c", "from semplan.cli import main; main()", *args],
                                stdout=full, stderr=subprocess.PIPE, text=True)
    assert result.returncode == 2
    assert "standard output" in result.stderr and "Traceback" not in result.stderr
    assert "Exception ignored" not in result.stderr


def test_names_over_255_bytes_in_map_and_include_are_input_errors(tmp_path):
    long = "m" * 300
    spec = tmp_path / "s.spec"
    spec.write_text(f'include "{long}.spec"\n' + TINY, encoding="utf-8")
    result = semplan("check", "syntax", spec)
    assert result.returncode == 2 and "255 bytes" in result.stderr and "Traceback" not in result.stderr
    spec.write_text(TINY, encoding="utf-8")
    result = semplan("check", "syntax", spec, "--map", f"{long}.yaml")
    assert result.returncode == 2 and "255 bytes" in result.stderr and "Traceback" not in result.stderr


# ---- item 5: several outputs, interrupts


def test_a_bad_second_output_leaves_the_first_unwritten(house, tmp_path):
    first = tmp_path / "out" / "c.json"
    result = run("synth", house / "specs" / "beer.spec", "-o", first, "--dot", house / "specs" / "beer.spec")
    assert result.exit_code == 2
    assert not first.exists()


def test_two_options_naming_one_file_are_refused(house, tmp_path):
    target = tmp_path / "x"
    result = run("synth", house / "specs" / "beer.spec", "-o", target, "--dot", target)
    assert result.exit_code == 2
    assert "-o and --dot both name" in result.output
    assert not target.exists()


def test_an_output_hard_linked_to_an_input_is_refused(house, tmp_path):
    rules = house / "specs" / "house-rules.spec"
    link = tmp_path / "alias.json"
    os.link(rules, link)
    before = rules.read_bytes()
    result = run("synth", house / "specs" / "beer.spec", "-o", link)
    assert result.exit_code == 2 and "input files" in result.output
    assert rules.read_bytes() == before


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_no_temporary_file_survives_a_signal_during_a_write(tmp_path, signum):
    """The signal arrives after the temporary file is written, just before it would be renamed."""
    target = tmp_path / "out.json"
    code = f"""
import os, signal
from semplan.cli import outputs
outputs.os.replace = lambda *a: os.kill(os.getpid(), {int(signum)})
outputs.OutputFiles({{'-o': {str(target)!r}}}).write({{{str(target)!r}: 'x' * 1_000_000}})
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode != 0
    assert list(tmp_path.iterdir()) == []


def test_outputs_must_be_checked_before_they_are_written(tmp_path):
    from semplan.cli.outputs import OutputFiles

    outputs = OutputFiles({"-o": tmp_path / "a"})
    with pytest.raises(ValueError):
        outputs.write({str(tmp_path / "b"): "x"})


# ---- item 6: fmt keeps what a file is, and formats only what parses

UGLY = "sensor s\naction beep\nIF   s then beep\n"


def test_fmt_keeps_the_mode(tmp_path):
    spec = tmp_path / "a.spec"
    spec.write_text(UGLY, encoding="utf-8")
    spec.chmod(0o600)
    assert run("fmt", spec).exit_code == 0
    assert spec.read_text(encoding="utf-8") == TINY
    assert stat.S_IMODE(spec.stat().st_mode) == 0o600


def test_fmt_formats_the_file_a_symlink_points_to_and_keeps_the_link(tmp_path):
    real = tmp_path / "real.spec"
    real.write_text(UGLY, encoding="utf-8")
    link = tmp_path / "link.spec"
    link.symlink_to(real.name)
    assert run("fmt", link).exit_code == 0
    assert link.is_symlink()
    assert real.read_text(encoding="utf-8") == TINY


def test_fmt_keeps_hard_links(tmp_path):
    one, two = tmp_path / "one.spec", tmp_path / "two.spec"
    one.write_text(UGLY, encoding="utf-8")
    os.link(one, two)
    assert run("fmt", one).exit_code == 0
    assert os.path.samefile(one, two)
    assert two.read_text(encoding="utf-8") == TINY


@pytest.mark.skipif(os.geteuid() != 0, reason="only root can give a file to another owner")
def test_fmt_keeps_the_owner(tmp_path):
    spec = tmp_path / "a.spec"
    spec.write_text(UGLY, encoding="utf-8")
    os.chown(spec, 4321, 4321)
    assert run("fmt", spec).exit_code == 0
    assert (spec.stat().st_uid, spec.stat().st_gid) == (4321, 4321)


def test_fmt_refuses_a_file_the_parser_rejects(tmp_path):
    spec = tmp_path / "a.spec"
    text = "sensor s\ninfinitely oftens\n"
    spec.write_text(text, encoding="utf-8")
    result = run("fmt", spec)
    assert result.exit_code == 2
    assert "syntax error" in result.output
    assert spec.read_text(encoding="utf-8") == text


# ---- item 8: deep nesting


def test_a_deeply_nested_controller_is_an_input_error(house, tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000, encoding="utf-8")
    result = semplan("check", "controller", house / "specs" / "beer.spec", deep)
    assert result.returncode == 2
    assert "nested too deeply" in one_line_error(result)


@pytest.mark.parametrize("state_id", ["1e400", "2.5", "true", '"7"'])
def test_a_state_id_that_is_no_whole_number_is_an_input_error(house, tmp_path, state_id):
    controller = tmp_path / "c.json"
    assert run("synth", house / "specs" / "beer.spec", "-o", controller).exit_code == 0
    data = controller.read_text(encoding="utf-8")
    first = json.loads(data)["states"][0]["id"]
    controller.write_text(data.replace(f'"id": {first},', f'"id": {state_id},', 1), encoding="utf-8")
    result = run("check", "controller", house / "specs" / "beer.spec", controller)
    assert result.exit_code == 2
    assert "not a whole number" in result.output


def test_a_chain_of_a_thousand_includes_is_an_error_not_a_stack_overflow(tmp_path):
    for i in range(1000):
        body = f'include "f{i + 1}.spec"\n' if i < 999 else TINY
        (tmp_path / f"f{i}.spec").write_text(body, encoding="utf-8")
    result = semplan("check", "syntax", tmp_path / "f0.spec")
    assert result.returncode == 2
    assert "nested more than 64 files deep" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("nesting", [
    "regions: " + "[" * 600 + "]" * 600,
    "regions: " + "{a: " * 600 + "1" + "}" * 600,
    "".join("  " * i + "k:\n" for i in range(600)) + "  " * 600 + "1",
])
def test_yaml_nested_600_deep_is_an_error_not_a_stack_overflow(tmp_path, nesting):
    plan = tmp_path / "deep.yaml"
    plan.write_text(nesting + "\n", encoding="utf-8")
    result = semplan("check", "map", plan)
    assert result.returncode == 2
    assert "nested more than 100 levels deep" in result.stderr and "Traceback" not in result.stderr


def test_a_scenario_nested_600_deep_is_an_error(house, tmp_path):
    scenario = tmp_path / "deep.yaml"
    scenario.write_text("events: " + "[" * 600 + "]" * 600 + "\n", encoding="utf-8")
    result = run("simulate", house / "specs" / "beer.spec", "--scenario", scenario)
    assert result.exit_code == 2
    assert "nested more than 100 levels deep" in result.output


# ---- item 3: what errors may quote


@pytest.fixture
def secrets(tmp_path):
    """A project folder beside files it must not quote."""
    (tmp_path / "shadow.spec").write_text("root:$6$SECRETHASH:19000:0:99999:7:::\n", encoding="utf-8")
    (tmp_path / ".env").write_text("API_KEY: SECRETVALUE\n", encoding="utf-8")
    (tmp_path / "stolen.yaml").write_text("API_KEY: SECRETVALUE\n", encoding="utf-8")
    project = tmp_path / "project"
    project.mkdir()
    (project / ".env").write_text("API_KEY: SECRETVALUE\n", encoding="utf-8")
    return project


@pytest.mark.parametrize("line, expected", [
    ('include "../shadow.spec"', "is outside"),
    ('include "/etc/passwd"', "expected a semplan spec, a .spec file"),
    ('include ".env"', "expected a semplan spec, a .spec file"),
    ('map "../.env"', "expected a floorplan, a .yaml or .yml file"),
    ('map "../stolen.yaml"', "is outside"),
])
def test_files_that_are_no_spec_or_map_are_never_quoted(secrets, line, expected):
    spec = secrets / "a.spec"
    spec.write_text(line + "\n" + TINY, encoding="utf-8")
    for args in (["check", "syntax", spec], ["check", "syntax", spec, "--json"]):
        result = semplan(*args)
        assert result.returncode == 2
        both = result.stdout + result.stderr
        assert expected in both
        assert "SECRET" not in both and "API_KEY" not in both


def test_the_language_server_does_not_quote_a_file_outside_the_folder(secrets):
    from semplan.lsp.analysis import FloorplanCache, compile_buffer, symbol_table

    spec = secrets / "a.spec"
    text = 'include "../shadow.spec"\n' + TINY
    spec.write_text(text, encoding="utf-8")
    _, diagnostics = compile_buffer(text, str(spec), symbol_table(text, str(spec), FloorplanCache()))
    messages = json.dumps([d.to_json() for d in diagnostics])
    assert "outside" in messages and "SECRET" not in messages and "API_KEY" not in messages


def test_an_option_allows_quoting_files_outside_the_folder(secrets):
    spec = secrets / "a.spec"
    spec.write_text('include "../shadow.spec"\n' + TINY, encoding="utf-8")
    result = semplan("--show-outside-files", "check", "syntax", spec)
    assert result.returncode == 2 and "SECRETHASH" in result.stderr


def test_a_broken_spec_inside_the_folder_is_still_quoted(tmp_path):
    (tmp_path / "rules.spec").write_text("alwayz s\n", encoding="utf-8")
    spec = tmp_path / "a.spec"
    spec.write_text('include "rules.spec"\n' + TINY, encoding="utf-8")
    result = semplan("check", "syntax", spec)
    assert result.returncode == 2 and "alwayz s" in result.stderr


# ---- item 7: escape sequences never reach the terminal

ESCAPES = "\x1b]0;pwned\x07\x1b[2J"


def test_an_escape_sequence_in_an_include_path_is_not_printed(tmp_path):
    spec = tmp_path / "a.spec"
    spec.write_text(f'include "{ESCAPES}x.spec"\n' + TINY, encoding="utf-8")
    result = semplan("check", "syntax", spec)
    assert result.returncode == 2
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr
    assert "\ufffd]0;pwned" in result.stderr


def test_an_escape_sequence_in_a_yaml_name_is_not_printed(tmp_path):
    house = (ROOT / "maps" / "house.yaml").read_text(encoding="utf-8")
    plan = tmp_path / "esc.yaml"
    plan.write_text(house.replace("  kitchen:     {box", '  "kitchen\\e[2J\\e]0;pwned\\a": {box', 1), encoding="utf-8")
    result = semplan("check", "map", plan)
    assert result.returncode == 2
    assert "\x1b" not in result.stderr and "\x07" not in result.stderr and "pwned" in result.stderr


def test_tables_show_control_characters_as_replacement_characters():
    from rich.table import Table

    from semplan.cli.common import _TerminalSafeConsole

    console = _TerminalSafeConsole(record=True, width=60, color_system="truecolor", force_terminal=True)
    table = Table()
    table.add_column("name")
    table.add_row(f"room{ESCAPES}")
    console.print(table)
    console.print(f"wrote {ESCAPES}", markup=False)
    shown = console.export_text(styles=False)
    assert "\x1b" not in shown and "\x07" not in shown
    assert shown.count("\ufffd") >= 4


def test_positions_are_not_read_as_emoji_codes(tmp_path):
    plan = tmp_path / "deep.yaml"
    plan.write_text("".join("  " * i + "k:\n" for i in range(120)) + "  " * 120 + "1\n", encoding="utf-8")
    result = semplan("check", "map", plan)
    assert f"{plan}:100:" in result.stderr


def test_dash_is_standard_output_for_compile(tiny, tmp_path):
    result = semplan("compile", tiny, "--to", "slugsin", "-o", "-", cwd=tmp_path)
    assert result.returncode == 0
    assert "[INPUT]" in result.stdout and "wrote" not in result.stdout
    assert not (tmp_path / "-").exists()
