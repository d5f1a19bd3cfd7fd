"""The campaign report in words: column heads, the endings of the runs and which of them is the good one."""

from __future__ import annotations

import re

from rich.console import Console

from semplan.campaign.report import html_report, summary_tables
from semplan.campaign.summary import summarize

BASE = {"chunk": 0, "seed": 7, "steps": 60, "duration": 30.0, "goal_counts": [1], "violations": [], "assumptions": [],
        "task": "done", "task_time": 20.0, "success": True, "excused": False, "delays": 1, "delay_seconds": 4.0,
        "late_steps": 2}
#: 3 runs that did the task and used all their steps, 1 that ran out of steps first, 1 the world excused
RECORDS = ([{**BASE, "run": i, "stop": "max-steps"} for i in range(3)]
           + [{**BASE, "run": 3, "stop": "max-steps", "task": "not-done", "task_time": None, "success": False,
               "goal_counts": [0]},
              {**BASE, "run": 4, "stop": "assumption-violated", "task": "not-done", "task_time": None,
               "success": False, "excused": True, "goal_counts": [0],
               "assumptions": [["after the robot opens each door, it is open", "h.spec:14:1"]]}])
CAMPAIGN = {"spec": "beer.spec", "faults": "f.yaml", "runs": 5, "seed": 0, "chunk": 2, "steps": 60,
            "sync": "on-completion", "samples": 2000, "key": "abc", "goal_order": "shortest"}
#: keys of --json that must not show as words a person reads
RAW = ("max-steps", "assumption-violated", "delayed_runs", "delayed_attempts", "delay_seconds", "late_runs",
       "late_steps", "p90", "goal_order")


def test_the_summary_tells_the_endings_apart_by_what_they_count_as():
    endings = summarize(RECORDS).endings
    assert endings == [{"stop": "max-steps", "verdict": "success", "runs": 3},
                       {"stop": "max-steps", "verdict": "failure", "runs": 1},
                       {"stop": "assumption-violated", "verdict": "excused", "runs": 1}]
    assert summarize(RECORDS).to_json([])["endings"] == endings


def test_the_terminal_report_names_the_endings_and_marks_the_good_one():
    console = Console(width=120, record=True)
    console.print(summary_tables(summarize(RECORDS), [{"rule": "infinitely often served", "origin": None}], {7: "w.yaml"}))
    shown = console.export_text()
    lines = shown.splitlines()
    good = next(line for line in lines if "used all its steps, and every goal was done" in line)
    assert re.search(r"\b3\b", good) and "success: the good ending" in good
    short = next(line for line in lines if "used all its steps, and not every goal was done" in line)
    assert "failure" in short and "good" not in short
    assert any("the world broke an assumption" in line and "excused" in line for line in lines)
    assert '"used all its steps" with a success is the good ending' in " ".join(shown.split())
    assert "runs held up" in shown and "seconds lost" in shown and "90 % done by" in shown
    assert not [word for word in RAW if word in shown]


def test_the_page_has_heads_in_words_and_the_good_ending():
    summary = summarize(RECORDS, success_when="served")
    page = html_report(summary, {"campaign": CAMPAIGN, "summary": summary.to_json([])}, {})
    heads = re.findall(r"<th>(.*?)</th>", page)
    assert "runs held up" in heads and "fastest" in heads and "counts as" in heads
    assert not [h for h in heads if "_" in h or h in RAW or not h]
    cells = re.findall(r"<td>(.*?)</td>", page)
    assert "fault model" in cells and "goal order" in cells and "runs per chunk" in cells
    assert "used all its steps, and &#x27;served&#x27; held" in cells and "success: the good ending" in cells
    assert "used all its steps, and &#x27;served&#x27; never held" in cells
    assert not [c for c in cells if c in RAW]
    assert "the good ending: the robot kept at its goals to the end" in page
