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
    assert "| house.spec | realizable | 0.50 | realizable |" in out and "| yes |" in out
    assert "1 of 1 projects LTLMoP compiles get its verdict" in out
    recorded.write_text(json.dumps({"house.spec": {"compiled": True, "realizable": False, "seconds": 0.5}}))
    assert bench().main(["--ltlmop", str(checkout), "--verdicts", str(recorded), "--work", str(tmp_path / "work2")]) == 1
