"""bench/ltlmop.py: it skips, saying why, without an LTLMoP checkout, and with recorded verdicts it imports
and checks each project and says where semplan agrees (a checkout of our own small project here)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from test_import_ltlmop import PATROL, project

BENCH = Path(__file__).resolve().parent.parent / "bench" / "ltlmop.py"


def bench():
    spec = importlib.util.spec_from_file_location("bench_ltlmop", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_without_a_checkout_it_skips_and_says_why(capsys, tmp_path):
    assert bench().main([]) == 0
    assert "skipped: no LTLMoP checkout" in capsys.readouterr().out
    assert bench().main(["--ltlmop", str(tmp_path)]) == 0
    assert "has no src/examples" in capsys.readouterr().out


def test_recorded_verdicts_are_compared(capsys, tmp_path):
    checkout = tmp_path / "checkout"
    (checkout / "src").mkdir(parents=True)
    folder = project(checkout / "src", PATROL).parent
    folder.rename(checkout / "src" / "examples")
    recorded = tmp_path / "verdicts.json"
    recorded.write_text(json.dumps({"house.spec": {"compiled": True, "realizable": True, "seconds": 0.5}}))
    code = bench().main(["--ltlmop", str(checkout), "--verdicts", str(recorded), "--work", str(tmp_path / "work"),
                         "--markdown"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "| house.spec | realizable | 0.50 | realizable |" in out and "| yes | compiled |" in out
    assert "1 of 1 projects LTLMoP compiles get its verdict" in out
    recorded.write_text(json.dumps({"house.spec": {"compiled": True, "realizable": False, "seconds": 0.5}}))
    assert bench().main(["--ltlmop", str(checkout), "--verdicts", str(recorded), "--work", str(tmp_path / "work2")]) == 1


def test_uncompiled_imports_from_a_copy_without_the_decomposed_file(capsys, tmp_path):
    """--uncompiled: the project is imported as an uncompiled checkout has it, so a decomposed regions file
    beside it (here one that does not match the spec's RegionMapping) is not read, and the row says so."""
    checkout = tmp_path / "checkout"
    (checkout / "src").mkdir(parents=True)
    folder = project(checkout / "src", PATROL, mapping="hall = p9").parent
    (folder / "house_decomposed.regions").write_text((folder / "rooms.regions").read_text())
    folder.rename(checkout / "src" / "examples")
    recorded = tmp_path / "verdicts.json"
    recorded.write_text(json.dumps({"house.spec": {"compiled": True, "realizable": True, "seconds": 0.5}}))
    common = ["--ltlmop", str(checkout), "--verdicts", str(recorded), "--markdown"]
    assert bench().main([*common, "--work", str(tmp_path / "compiled")]) == 1
    assert "piece 'p9' is not in house_decomposed.regions" in capsys.readouterr().out
    assert bench().main([*common, "--work", str(tmp_path / "uncompiled"), "--uncompiled"]) == 0
    out = capsys.readouterr().out
    assert "| house.spec | realizable | 0.50 | realizable |" in out and "| yes | uncompiled |" in out
