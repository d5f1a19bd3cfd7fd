"""The trace as a terminal table (rich): one row per controller step."""

from __future__ import annotations

from rich.markup import escape
from rich.table import Table

from semplan.logic.expr import Value


def format_sensors(sensors: dict[str, Value]) -> str:
    """True booleans by name, false ones left out, other values as name=value."""
    shown = [name if value is True else f"{name}={value}" for name, value in sensors.items() if value is not False]
    return ", ".join(shown) or "-"


def trace_table(trace) -> Table:
    table = Table(title=f"{trace.spec_name} / {trace.scenario} (seed {trace.seed}, sync {trace.sync})", title_justify="left")
    for column, style in (("step", "bold"), ("t (s)", None), ("location", "cyan"), ("A(x,y)", None),
                          ("actions", "magenta"), ("sensors", None), ("what happened", "green")):
        table.add_column(column, style=style, justify="right" if column in ("step", "t (s)") else "left", overflow="fold")
    for step in trace.steps:
        actual = step.actual_region if step.actual_region != step.location else "="
        happened = escape(step.words) + "".join(f"\n[yellow]! {escape(e)}[/yellow]" for e in step.events)
        table.add_row(
            str(step.index),
            f"{step.start_time:.1f}",
            escape(str(step.location)),
            escape(str(actual)) + (f" (via {', '.join(step.regions_crossed[:-1])})" if len(step.regions_crossed) > 1 else ""),
            escape(", ".join(step.actions) or "-"),
            escape(format_sensors(step.sensors)),
            happened,
        )
    return table
