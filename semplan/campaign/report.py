"""A campaign's summary for people: rich tables on the terminal, a self-contained HTML page with plots.

The plots are drawn by matplotlib into SVG text that the page carries inline,
so the page needs no other file and no network.
"""

from __future__ import annotations

import html
import io
import textwrap
from pathlib import Path

from rich.console import Group
from rich.markup import escape
from rich.table import Table

from semplan.campaign.summary import CampaignSummary


def where(origin: str | None) -> str:
    """``file:line:col`` with the file relative to the working directory when it lies below it."""
    if not origin or origin.count(":") < 2:
        return origin or ""
    path, line, column = origin.rsplit(":", 2)
    try:
        path = str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        pass
    return f"{path}:{line}:{column}"


def _percent(x: float | None) -> str:
    """One decimal, or as many as it takes not to round a rate that is not 0 or 1 to 0.0 % or 100.0 %."""
    if x is None:
        return "-"
    for digits in (1, 2, 3):
        text = f"{100 * x:.{digits}f}"
        if float(text) not in (0.0, 100.0) or min(abs(x), abs(1.0 - x)) < 1e-12:
            return f"{text} %"
    return f"{text} %"


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def headline(summary: CampaignSummary) -> str:
    low, high = summary.interval
    reentered = (f"; {_runs(summary.runs_reentered)} carried on after a failed move"
                 f" ({summary.reentries} re-entr{'y' if summary.reentries == 1 else 'ies'})" if summary.reentries else "")
    if summary.counted == 0:
        return f"{_runs(summary.runs)}, none counted: the world broke or never kept an assumption in every run{reentered}"
    return (
        f"success{f' ({_success_words(summary)})' if summary.success_when else ''} {_percent(summary.rate)}"
        f" ({summary.successes} of {summary.counted} counted runs), 95 % confidence {_percent(low)} to {_percent(high)}"
        + (f"; {_runs(summary.runs - summary.counted)} excused (an assumption broken or never kept by the world"
           + (", or a rule broken only on a late sensor report)" if summary.late_violations else ")")
           if summary.runs > summary.counted else "")
        + reentered
        + (f"; {_runs(summary.cut_short)} ran out of steps before {_success_words(summary)} (more --steps?)"
           if summary.cut_short else "")
    )


def _success_words(summary: CampaignSummary) -> str:
    return f"'{summary.success_when}' held" if summary.success_when else "every goal was done"


#: how a run stopped, in words (the ``stop`` of its record)
STOP_WORDS = {
    "max-steps": "used all its steps",
    "settled": "settled into idling",
    "blocked": "stopped at a move that failed",
    "guarantee-violated": "the robot broke a safety rule",
    "assumption-violated": "the world broke an assumption",
    "robot-fault": "the robot failed",
    "interrupted": "interrupted",
}
#: what a run counts as (``semplan.campaign.summary.verdict``), in words
VERDICT_WORDS = {
    "success": "success: the good ending",
    "failure": "failure",
    "excused": "excused: the world's doing, not counted",
}
#: the colour of each verdict, in the terminal and on the page
VERDICT_COLOURS = {"success": "#2e8b57", "failure": "#c0392b", "excused": "#999999"}
#: why the most common ending is "used all its steps", said under the table and the plot
GOOD_ENDING = ("a run goes on to its last step unless something stops it sooner, so \"used all its steps\" with"
               " a success is the good ending: the robot kept at its goals to the end")
#: the figures of the time to the task goal, in words
TIME_WORDS = {"min": "fastest", "median": "median", "p90": "90 % done by", "max": "slowest", "mean": "mean"}
#: the counts of ``CampaignSummary.disturbances``, in words
DISTURBANCE_WORDS = {
    "delayed_runs": "runs held up", "delayed_attempts": "attempts held up", "delay_seconds": "seconds lost",
    "late_runs": "runs with a late report", "late_steps": "steps on a late report",
}
#: the campaign's settings (``--json``'s ``campaign``), in words
SETTING_WORDS = {
    "spec": "spec", "faults": "fault model", "runs": "runs", "seed": "seed", "chunk": "runs per chunk",
    "steps": "steps per run", "sync": "sensor sampling (--sync)", "samples": "roadmap samples",
    "key": "campaign key (checked by --resume)", "success_when": "success when",
}


def ending(summary: CampaignSummary, stop: str, judged: str) -> str:
    """A run's ending in words: how it stopped, and whether it did what counts as success."""
    done = _success_words(summary) if judged == "success" else (
        f"'{summary.success_when}' never held" if summary.success_when else "not every goal was done")
    return f"{STOP_WORDS.get(stop, stop)}, and {done}"


def time_figures(summary: CampaignSummary) -> dict[str, str]:
    """The time to the task goal by figure in words, one decimal; empty when no run got there."""
    return {TIME_WORDS.get(name, name): f"{value:.1f}" for name, value in (summary.time_stats() or {}).items()}


def disturbance_figures(summary: CampaignSummary) -> dict[str, str]:
    """What the delays and late reports did, by count in words."""
    return {DISTURBANCE_WORDS.get(name, name): f"{value:.1f}" if name == "delay_seconds" else str(value)
            for name, value in summary.disturbances.items()}


def warnings(summary: CampaignSummary) -> list[str]:
    """What makes the success rate mean less than it seems."""
    if not summary.measures_nothing:
        return []
    if summary.success_when:
        return [f"'{summary.success_when}' held at step 0 in every successful run, before the robot did anything:"
                " the campaign measured nothing; name an event the robot has to bring about"]
    return ["every goal held at step 0 in every successful run, before the robot did anything (a goal whose"
            " condition never arose, or that the start already fulfils): the campaign measured nothing;"
            ' name the event that counts as success with --success-when, e.g. --success-when "served"']


def summary_tables(summary: CampaignSummary, goals: list[dict], worst_files: dict[int, str]) -> Group:
    """The terminal report: outcomes, time to the task goal, goals, rules broken, worst runs."""
    parts: list = []
    endings = Table(title="how the runs ended", title_justify="left", caption=GOOD_ENDING, caption_justify="left")
    endings.add_column("ending")
    endings.add_column("runs", justify="right")
    endings.add_column("counts as")
    for row in summary.endings:
        colour = VERDICT_COLOURS[row["verdict"]]
        endings.add_row(escape(ending(summary, row["stop"], row["verdict"])), str(row["runs"]),
                        f"[{colour}]{VERDICT_WORDS[row['verdict']]}[/{colour}]")
    parts.append(endings)
    figures = time_figures(summary)
    if figures:
        times = Table(title="time to the task goal (simulated seconds)", title_justify="left")
        for name in figures:
            times.add_column(name, justify="right")
        times.add_row(*figures.values())
        parts.append(times)
    reached = Table(title="goals", title_justify="left")
    reached.add_column("goal")
    reached.add_column("where")
    reached.add_column("runs that reached it", justify="right")
    reached.add_column("times per run", justify="right")
    unneeded = summary.goals_not_needed if any(summary.goals_not_needed) else []
    if unneeded:
        reached.add_column("runs it was not needed", justify="right")
    for number, (goal, n, mean) in enumerate(zip(goals, summary.goals_reached, summary.goals_mean)):
        reached.add_row(escape(goal["rule"]), where(goal["origin"]), f"{n} ({_percent(n / summary.counted if summary.counted else None)})",
                        f"{mean:.1f}", *([str(unneeded[number])] if unneeded else []))
    parts.append(reached)
    for title, rows in (("safety rules broken by the robot", summary.violations),
                        ("assumptions broken by the world (runs excused)", summary.assumptions),
                        ("of those, broken only on a late sensor report", summary.late_assumptions),
                        ("rules broken only on a late sensor report (runs excused)", summary.late_violations)):
        if rows:
            table = Table(title=title, title_justify="left")
            table.add_column("rule")
            table.add_column("where")
            table.add_column("runs", justify="right")
            for row in rows:
                table.add_row(escape(row["rule"]), where(row["origin"]), str(row["runs"]))
            parts.append(table)
    moved = summary.disturbances
    if moved["delayed_runs"] or moved["late_runs"]:
        table = Table(title="delays and late reports", title_justify="left")
        figures = disturbance_figures(summary)
        for column in figures:
            table.add_column(column, justify="right")
        table.add_row(*figures.values())
        parts.append(table)
    if summary.worst:
        worst = Table(title="worst runs (each file's header has the command that replays it)", title_justify="left")
        for column in ("run", "seed", "how it stopped", "time to goal", "rules broken"):
            worst.add_column(column)
        worst.add_column("scenario", no_wrap=True, overflow="fold")  # the file to replay: whole, or else folded
        for r in summary.worst:
            task = "never" if r["task_time"] is None else f"{r['task_time']:.1f} s"
            worst.add_row(str(r["run"]), str(r["seed"]), STOP_WORDS.get(r["stop"], escape(r["stop"])), task,
                          str(len(r["violations"])), escape(worst_files.get(r["run"], "")))
        parts.append(worst)
    return Group(*parts)


# -- the HTML page ---------------------------------------------------------------------------------------------------


def _svg(figure) -> str:
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight")
    text = buffer.getvalue()
    return text[text.index("<svg"):]


#: what needs matplotlib, in the message when it is missing (semplan.extras)
REPORT_FEATURE = "campaign --report (its plots)"


def plots(summary: CampaignSummary) -> dict[str, str]:
    """Inline SVG plots by title: histogram and CDF of time to the goal, outcomes, violations per rule."""
    from semplan.extras import require

    require("matplotlib", REPORT_FEATURE).use("Agg")
    from matplotlib.figure import Figure

    pictures: dict[str, str] = {}
    times = sorted(summary.task_times)
    if times:
        figure = Figure(figsize=(6, 3.2))
        axes = figure.subplots()
        axes.hist(times, bins=min(40, max(5, len(set(times)))), color="#4878a8")
        axes.set_xlabel("time to the task goal (simulated s)")
        axes.set_ylabel("runs")
        pictures["time to the task goal"] = _svg(figure)
        figure = Figure(figsize=(6, 3.2))
        axes = figure.subplots()
        axes.step(times, [(i + 1) / summary.counted for i in range(len(times))], where="post", color="#4878a8")
        axes.set_xlabel("time to the task goal (simulated s)")
        axes.set_ylabel("fraction of counted runs done")
        axes.set_ylim(0, 1)
        axes.grid(alpha=0.3)
        pictures["cumulative: runs done by time t"] = _svg(figure)
    endings = [{"rule": ending(summary, r["stop"], r["verdict"]), "origin": None, "runs": r["runs"],
                "colour": VERDICT_COLOURS[r["verdict"]]} for r in summary.endings]
    for title, rows, colour in (("safety rules broken (runs)", summary.violations, "#c0392b"),
                                ("assumptions broken by the world (runs)", summary.assumptions, "#999999"),
                                ("rules broken only on a late report (runs)", summary.late_violations, "#e67e22"),
                                ("how the runs ended", endings, None)):
        if not rows:
            continue
        labels = ["\n".join(textwrap.wrap(r["rule"] + (f" ({where(r['origin'])})" if r["origin"] else ""), 40))
                  for r in rows]
        figure = Figure(figsize=(6, 0.5 + 0.3 * sum(label.count("\n") + 1 for label in labels)))
        axes = figure.subplots()
        axes.barh(labels[::-1], [r["runs"] for r in rows][::-1], color=[colour or r["colour"] for r in rows][::-1])
        axes.set_xlabel("runs")
        if colour is None:  # the endings: a legend of what each colour counts as
            from matplotlib.patches import Patch

            shown = dict.fromkeys(r["verdict"] for r in summary.endings)
            axes.legend(handles=[Patch(color=VERDICT_COLOURS[v], label=VERDICT_WORDS[v]) for v in shown],
                        loc="upper center", bbox_to_anchor=(0.5, -0.35), fontsize="small", frameon=False)
        pictures[title] = _svg(figure)
    return pictures


def html_report(summary: CampaignSummary, data: dict, worst_files: dict[int, str]) -> str:
    """A self-contained page: the headline, the plots, the tables and the worst runs."""
    esc = html.escape
    sections = [f"<figure><figcaption>{esc(t)}</figcaption>{svg}</figure>" for t, svg in plots(summary).items()]

    def table(head: list[str], rows: list[list]) -> str:
        cells = "".join(f"<th>{esc(h)}</th>" for h in head)
        body = "".join("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in row) + "</tr>" for row in rows)
        return f"<table><tr>{cells}</tr>{body}</table>"

    campaign = data["campaign"]
    figures = time_figures(summary)
    moved = disturbance_figures(summary)
    tables = [
        "<h2>Campaign</h2>" + table(["setting", "value"],
                                    [[SETTING_WORDS.get(k, k.replace("_", " ")), v] for k, v in campaign.items()]
                                    + ([["why that many steps", data["steps"]["why"]]] if "steps" in data else [])),
        "<h2>How the runs ended</h2>"
        + table(["ending", "runs", "counts as"], [[ending(summary, r["stop"], r["verdict"]), r["runs"],
                                                   VERDICT_WORDS[r["verdict"]]] for r in summary.endings])
        + f"<p>{esc(GOOD_ENDING[0].upper() + GOOD_ENDING[1:])}.</p>",
        "<h2>Time to the task goal (s)</h2>" + table(list(figures), [list(figures.values())]) if figures else "",
        "<h2>Goals</h2>" + table(["goal", "where", "runs that reached it", "times per run", "runs it was not needed"],
                                 [[g["rule"], where(g["origin"]), g["runs_reached"], f"{g['mean_times']:.1f}",
                                   g.get("runs_not_needed", 0)] for g in data["summary"]["goals"]]),
        *(f"<h2>{esc(title)}</h2>" + (table(["rule", "where", "runs"], [[v["rule"], where(v["origin"]), v["runs"]] for v in rows])
                                    if rows else "<p>none</p>")
          for title, rows in (("Safety rules broken by the robot", summary.violations),
                              ("Assumptions broken by the world (runs excused)", summary.assumptions),
                              ("Assumptions broken only on a late sensor report (of those above)", summary.late_assumptions),
                              ("Rules broken only on a late sensor report (runs excused)", summary.late_violations))),
        "<h2>Delays and late reports</h2>" + table(list(moved), [list(moved.values())]),
        "<h2>Worst runs</h2>"
        + table(["run", "seed", "how it stopped", "time to goal (s)", "rules broken", "scenario file"],
                [[r["run"], r["seed"], STOP_WORDS.get(r["stop"], r["stop"]),
                  "never" if r["task_time"] is None else f"{r['task_time']:.1f}",
                  len(r["violations"]), worst_files.get(r["run"], "")] for r in summary.worst]),
    ]
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>semplan campaign: {esc(str(campaign.get('spec', '')))}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em auto; max-width: 62em; color: #222; }}
.headline {{ font-size: 1.3em; padding: .6em 1em; background: #eef3f8; border-left: 6px solid #4878a8; }}
.warning {{ padding: .6em 1em; background: #fdf5e6; border-left: 6px solid #e67e22; }}
figure {{ display: inline-block; margin: 1em 1em 0 0; vertical-align: top; }}
figcaption {{ font-weight: 600; }}
figure svg {{ max-width: 30em; height: auto; }}
table {{ border-collapse: collapse; margin: .5em 0 1.5em; }}
td, th {{ border: 1px solid #ccc; padding: .25em .6em; text-align: left; }}
</style></head><body>
<h1>Fault campaign: {esc(str(campaign.get('spec', '')))}</h1>
<p class="headline">{esc(headline(summary))}</p>
{''.join(f'<p class="warning">warning: {esc(w)}</p>' for w in warnings(summary))}
{''.join(sections)}
{''.join(tables)}
</body></html>
"""
