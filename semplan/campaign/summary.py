"""What a campaign's runs add up to: success rate with its confidence interval, times, rules broken, worst runs."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

#: the normal quantile of a two-sided 95 % interval
Z95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion; sound at 0 and at n successes, unlike the normal one."""
    if trials == 0:
        return (0.0, 1.0)
    p = successes / trials
    denominator = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))


def quantile(sorted_values: list[float], q: float) -> float:
    """Linear interpolation between the closest ranks."""
    position = q * (len(sorted_values) - 1)
    low = math.floor(position)
    high = min(low + 1, len(sorted_values) - 1)
    return sorted_values[low] + (sorted_values[high] - sorted_values[low]) * (position - low)


def badness(record: dict) -> tuple:
    """Sort key, worst first: rules broken, then task never done or blocked, then slowest to the goal."""
    task = record["task_time"]
    return (
        -len(record["violations"]),
        record["success"],
        -(task if task is not None else math.inf),
        record["run"],
    )


@dataclass
class CampaignSummary:
    runs: int
    #: runs in which the world kept the spec's assumptions: these judge the controller
    counted: int
    successes: int
    interval: tuple[float, float]
    stops: dict[str, int]
    task_times: list[float]
    #: rule text and origin -> runs that broke it
    violations: list[dict]
    assumptions: list[dict]
    #: rules broken in the world only because a sensor reached the controller late (runs excused)
    late_violations: list[dict]
    #: of ``assumptions``, those the controller's late readings broke while the world kept them
    late_assumptions: list[dict]
    #: what the delays and late reports of the fault model did: runs touched, attempts held up, seconds lost,
    #: steps the controller chose on a late report
    disturbances: dict
    #: per goal: runs in which it was reached, and how often it was reached in a run on average
    goals_reached: list[int]
    goals_mean: list[float]
    worst: list[dict]
    #: runs in which the controller was re-entered after a failed move, and re-entries in all (docs/simulation.md)
    runs_reentered: int = 0
    reentries: int = 0
    #: counted runs that used up their steps before they succeeded (they count as failures)
    cut_short: int = 0
    #: successful runs that were done at step 0 already (every goal held before the robot did anything)
    done_at_start: int = 0
    #: the event that counted as success (``--success-when``), or None: the task being done
    success_when: str | None = None
    #: per goal: counted runs in which its condition never arose (it was never needed)
    goals_not_needed: list[int] = field(default_factory=list)
    #: how the runs ended and what each ending counts as: ``{"stop", "verdict", "runs"}``, most runs first; the
    #: verdict is "success", "failure" or "excused" (``stops`` alone cannot tell a max-steps run that did its task
    #: from one that ran out of steps before it)
    endings: list[dict] = field(default_factory=list)

    @property
    def measures_nothing(self) -> bool:
        """Every success was there at step 0: the runs said nothing about what the robot does."""
        return self.successes > 0 and self.done_at_start == self.successes

    @property
    def rate(self) -> float | None:
        return self.successes / self.counted if self.counted else None

    def time_stats(self) -> dict | None:
        if not self.task_times:
            return None
        ordered = sorted(self.task_times)
        return {
            "min": ordered[0], "median": quantile(ordered, 0.5), "p90": quantile(ordered, 0.9),
            "max": ordered[-1], "mean": sum(ordered) / len(ordered),
        }

    def to_json(self, goals: list[dict]) -> dict:
        return {
            "runs": self.runs,
            "counted": self.counted,
            "excused": self.runs - self.counted,
            "successes": self.successes,
            "success_rate": self.rate,
            "confidence_95": list(self.interval),
            "stops": self.stops,
            "endings": self.endings,
            "runs_reentered": self.runs_reentered,
            "reentries": self.reentries,
            "task_time": self.time_stats(),
            "goals": [{**goal, "runs_reached": n, "mean_times": round(m, 3), "runs_not_needed": unneeded}
                      for goal, n, m, unneeded in zip(goals, self.goals_reached, self.goals_mean, self.goals_not_needed)],
            "violations": self.violations,
            "assumptions_broken": self.assumptions,
            "late_violations": self.late_violations,
            "late_assumptions": self.late_assumptions,
            "disturbances": self.disturbances,
            "worst": self.worst,
            "cut_short": self.cut_short,
            "done_at_start": self.done_at_start,
            "measures_nothing": self.measures_nothing,
            "success_when": self.success_when,
        }


def _by_rule(records: list[dict], key: str) -> list[dict]:
    counts = Counter((text, origin) for r in records for text, origin in r.get(key, ()))
    return [{"rule": text, "origin": origin, "runs": n} for (text, origin), n in counts.most_common()]


def disturbances(records: list[dict]) -> dict:
    """How many runs had an action held up or a late report, how many attempts, seconds and steps in all
    (records written before delays existed count none)."""
    return {
        "delayed_runs": sum(1 for r in records if r.get("delays")),
        "delayed_attempts": sum(r.get("delays", 0) for r in records),
        "delay_seconds": round(sum(r.get("delay_seconds", 0.0) for r in records), 3),
        "late_runs": sum(1 for r in records if r.get("late_steps")),
        "late_steps": sum(r.get("late_steps", 0) for r in records),
    }


def verdict(record: dict) -> str:
    """What a run counts as: a success, a failure of the controller, or excused (the world is to blame)."""
    return "success" if record["success"] else "excused" if record["excused"] else "failure"


def summarize(records: list[dict], worst: int = 5, success_when: str | None = None) -> CampaignSummary:
    # a run that succeeded is never excused (RunVerdict.excused); a record that says both counts as a success
    counted = [r for r in records if r["success"] or not r["excused"]]
    successes = sum(1 for r in counted if r["success"])
    goals = len(records[0]["goal_counts"]) if records else 0
    return CampaignSummary(
        runs=len(records),
        counted=len(counted),
        successes=successes,
        interval=wilson_interval(successes, len(counted)),
        stops=dict(Counter(r["stop"] for r in records).most_common()),
        task_times=[r["task_time"] for r in counted if r["task_time"] is not None],
        violations=_by_rule(counted, "violations"),
        assumptions=_by_rule(records, "assumptions"),
        late_violations=_by_rule(records, "late_violations"),
        late_assumptions=_by_rule(records, "late_assumptions"),
        disturbances=disturbances(records),
        goals_reached=[sum(1 for r in counted if r["goal_counts"][i]) for i in range(goals)],
        goals_mean=[sum(r["goal_counts"][i] for r in counted) / len(counted) if counted else 0.0 for i in range(goals)],
        worst=sorted(counted, key=badness)[:worst],
        # records written before re-entry existed have no count
        runs_reentered=sum(1 for r in records if r.get("reentries", 0)),
        reentries=sum(r.get("reentries", 0) for r in records),
        cut_short=sum(1 for r in counted if r["stop"] == "max-steps" and not r["success"]),
        # records written before this was kept have none
        done_at_start=sum(1 for r in counted if r["success"] and r.get("done_at_start")),
        success_when=success_when,
        # records written before this was kept have none: they count as needed
        goals_not_needed=[sum(1 for r in counted if r.get("goals_not_needed", [False] * goals)[i]) for i in range(goals)],
        endings=[{"stop": stop, "verdict": judged, "runs": n}
                 for (stop, judged), n in Counter((r["stop"], verdict(r)) for r in records).most_common()],
    )
