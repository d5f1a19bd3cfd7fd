"""``semplan campaign``: thousands of randomized runs of one controller, locally or on a Dask cluster."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import click

from semplan.cli.common import (
    EXIT_NEGATIVE,
    OutputFiles,
    console,
    emit_json,
    err_console,
    json_option,
    load_gr1,
    map_option,
    spec_argument,
    spec_inputs,
    user_errors,
    write_output,
)
from semplan.cli.commands.diagnose import strict_option, vacuity_gate
from semplan.cli.commands.simulate import goal_order_option, reenter_option
from semplan.cli.commands.synth import _status
from semplan.errors import SemplanError
from semplan.runtime.policies import GOAL_ORDERS, MAX_SIMULATED_STEPS

#: runs of one campaign: every run's record (about 2 KB) is kept for the statistics and the worst runs
MAX_RUNS = 200_000
#: chunks of one campaign: each is a Dask task, and a scheduler with 200,000 of them takes minutes and GBs
MAX_CHUNKS = 10_000


def register(main: click.Group, check: click.Group) -> None:
    from semplan.runtime.policies import DEFAULT_MAX_STEPS, SYNC_POLICIES

    @main.command()
    @spec_argument
    @map_option
    @click.option("--faults", "faults_path", required=True, type=click.Path(dir_okay=False), help="Fault model YAML (docs/campaigns.md).")
    @click.option("--runs", type=click.IntRange(1, None), required=True,
                  help=f"How many randomized runs (at most {MAX_RUNS:,}: each run's record is kept for the statistics).")
    @click.option("--seed", type=int, default=0, show_default=True, help="Seed of the roadmap and of every run's draw.")
    @click.option("--workers", type=click.IntRange(1, None), help="Local worker processes [default: the machine's cores].")
    @click.option("--scheduler", help="Address of a running Dask scheduler (tcp://host:8786) instead of a local cluster.")
    @click.option("--dashboard", is_flag=True, help="Print the address of the cluster's Dask dashboard (a local cluster's is on 127.0.0.1).")
    @click.option("--out", "out_path", type=click.Path(dir_okay=False), help="Stream the run records to this JSON Lines file.")
    @click.option("--resume", is_flag=True, help="Continue the campaign in --out: skip the chunks it already holds.")
    @click.option("--report", "report_path", type=click.Path(dir_okay=False), help="Write a self-contained HTML report with plots.")
    @click.option("--worst", type=click.IntRange(0, None), default=5, show_default=True, help="Write this many worst runs as scenario files.")
    @click.option("--worst-dir", type=click.Path(file_okay=False), help="Where the worst runs go [default: beside --out, else campaign-worst].")
    @click.option("--chunk", "chunk_size", type=click.IntRange(1, None),
                  help=f"Runs per chunk, at most {MAX_CHUNKS:,} chunks [default: runs/16, at most 50].")
    @click.option("--steps", type=click.IntRange(1, None),
                  help=f"Controller steps per run, at most {MAX_SIMULATED_STEPS:,} [default: 3 times what a run without faults needs to reach every goal, at least {DEFAULT_MAX_STEPS}].")
    @click.option("--sync", type=click.Choice(list(SYNC_POLICIES)), default="on-completion", show_default=True,
                  help="When the sensors are sampled (docs/simulation.md).")
    @click.option("--samples", type=click.IntRange(50, None), default=2000, show_default=True, help="Roadmap samples.")
    @click.option("--success-when", "success_when", metavar="EVENT",
                  help='A run succeeds when EVENT, written as in the spec (e.g. "served"), holds at some moment, '
                       "instead of when every goal was done (docs/campaigns.md).")
    @reenter_option
    @goal_order_option
    @strict_option
    @json_option
    @user_errors
    def campaign(spec, map_path, faults_path, runs, seed, workers, scheduler, dashboard, out_path, resume, report_path, worst,
                 worst_dir, chunk_size, steps, sync, samples, success_when, reenter, goal_order, strict, as_json):
        """Run the controller of SPEC in RUNS households drawn from a fault model.

        Solves once, ships the controller and the floorplan to the workers and
        reports the success rate with a 95 % confidence interval, the time to
        the task goal, the rules broken and the worst runs as scenario files
        that `semplan simulate --scenario` replays. Exit codes: 0 no safety
        rule broken, 1 unrealizable or a rule broken in some run, 2 bad input.
        """
        from semplan.campaign.controller import campaign_controller
        from semplan.campaign.report import REPORT_FEATURE
        from semplan.extras import require

        require("distributed", "semplan campaign (runs on Dask)")
        if report_path:
            require("matplotlib", REPORT_FEATURE)
        from semplan.campaign.driver import CampaignRun, dask_client, default_chunk_size, prepare, run_campaign
        from semplan.campaign.faults import load_faults
        from semplan.campaign.results import ResultStore
        from semplan.campaign.runner import plan_chunks
        from semplan.world.loader import load_floorplan

        if resume and not out_path:
            raise SemplanError("--resume continues the campaign in --out; give --out")
        if runs > MAX_RUNS:
            raise SemplanError(f"--runs {runs} is more than the {MAX_RUNS:,} runs of one campaign (each run's record is "
                               f"kept for the statistics): for more, run campaigns of other --seed values")
        if steps and steps > MAX_SIMULATED_STEPS:
            raise SemplanError(f"--steps {steps} is more than the {MAX_SIMULATED_STEPS:,} controller steps a campaign's run may take "
                               f"(each run's scenario is drawn step by step before it starts): give at most {MAX_SIMULATED_STEPS:,}")
        if chunk_size and -(-runs // chunk_size) > MAX_CHUNKS:
            raise SemplanError(f"--runs {runs} in chunks of {chunk_size} is {-(-runs // chunk_size):,} chunks; at most "
                               f"{MAX_CHUNKS:,}: give --chunk {-(-runs // MAX_CHUNKS)} or more (or leave it out)")
        gr1 = load_gr1(spec, map_path)
        floor_path = map_path or gr1.metadata.get("map")
        if not floor_path:
            raise SemplanError(f"{spec}: a campaign needs a floorplan: give --map or a map line in the spec")
        floorplan = load_floorplan(str(floor_path))
        faults = load_faults(faults_path)
        event = _success_event(success_when, gr1, spec, map_path)
        inputs = spec_inputs(gr1, spec, floor_path, faults_path)
        # before the runs: --out and --report are two files, neither an input, both writable
        OutputFiles({"--out": out_path, "--report": report_path}, inputs)
        with _status("solving", as_json):
            controller = campaign_controller(gr1)
        if controller is None:
            if as_json:
                emit_json({"ok": False, "realizable": False, "message": "the spec is unrealizable; nothing to run"})
            else:
                console.print("[red]unrealizable[/red]: no controller satisfies the spec, so there is nothing to run")
            sys.exit(EXIT_NEGATIVE)
        vacuity = vacuity_gate(gr1, "default", strict, as_json)
        with _status("checking the inputs" if steps else "choosing the steps from a run without faults", as_json):
            job = prepare(gr1, controller, floorplan, faults, seed=seed, steps=steps, sync=sync, samples=samples,
                          reenter=reenter, goal_order=goal_order).judged_by(event)
        chunk_size = chunk_size or default_chunk_size(runs)
        chunks = plan_chunks(runs, chunk_size)
        identity = {"spec": spec, "faults": faults_path, "runs": runs, "seed": seed, "chunk": chunk_size,
                    "steps": job.steps, "sync": sync, "samples": samples, "key": job.key,
                    **({"success_when": success_when} if event else {})}
        if worst_dir is None:
            worst_dir = Path(out_path).with_name(Path(out_path).stem + "-worst") if out_path else Path("campaign-worst")
        worst_dir = Path(worst_dir)
        _replaceable(worst_dir / controller.file_name, controller.mark)  # before the runs, not after
        with ResultStore(identity, chunks, out_path, resume) as store:  # --out stays locked until the runs are done
            if len(store.done) < len(chunks):
                with _progress(as_json, runs, len(store.records)) as advance, dask_client(scheduler, workers) as client:
                    if dashboard:
                        err_console.print(f"Dask dashboard: {client.dashboard_link}", markup=False)
                    result = run_campaign(client, job, runs, chunk_size, store, on_chunk=advance)
            else:  # --resume of a finished campaign: only the report
                result = CampaignRun(store, 0.0, 0, {}, 0.0)
        from semplan.campaign.report import warnings
        from semplan.campaign.summary import summarize

        summary = summarize(store.records, worst, success_when if event else None)
        worst_files = _write_worst(job, summary.worst, worst_dir, spec, map_path, inputs) if summary.worst else {}
        goals = [{"rule": c.text, "origin": str(c.origin) if c.origin else None} for c in gr1.sys_liveness]
        data = {
            "ok": not summary.violations,
            "campaign": identity,
            "controller": {"form": "symbolic", "bdd_nodes": controller.nodes},
            "steps": job.steps_choice.to_json(),
            "vacuity": vacuity,
            "summary": summary.to_json(goals),
            "warnings": warnings(summary),
            "worst_files": {str(k): v for k, v in worst_files.items()},
            "results": out_path,
            "timing": _timing(result),
        }
        if report_path:
            from semplan.campaign.report import html_report

            write_output(report_path, html_report(summary, data, worst_files), inputs + ((out_path,) if out_path else ()))
        if as_json:
            emit_json(data)
        else:
            from semplan.campaign.report import headline, summary_tables

            console.print(f"symbolic controller of {controller.nodes:,} BDD nodes; {job.steps_choice.explain()}", highlight=False)
            console.print(summary_tables(summary, goals, worst_files))
            style = "red" if summary.violations else "green"
            console.print(f"[{style}]{headline(summary)}[/{style}]", highlight=False)
            for warning in data["warnings"]:
                err_console.print(f"[bold yellow]warning:[/] {warning}", highlight=False)
            timing = data["timing"]
            if timing["computed_runs"]:
                console.print(f"{timing['computed_runs']} runs in {timing['wall_seconds']:.1f} s"
                              f" ({timing['runs_per_second']:.1f} runs/s)", highlight=False)
            for written in (out_path, report_path):
                if written:
                    console.print(f"wrote {written}", markup=False)
        if summary.violations:
            sys.exit(EXIT_NEGATIVE)


def _success_event(text: str | None, gr1, spec: str, map_path: str | None):
    """``--success-when`` compiled against the spec's own names, or None when it is not given."""
    if text is None:
        return None
    if spec.endswith(".slugsin"):
        raise SemplanError("--success-when needs a .spec file: a .slugsin file has no language to write the event in")
    from semplan.campaign.evaluate import success_event
    from semplan.spec.parser import read_source

    return success_event(text, gr1, read_source(spec), spec, map_path)


class _progress:
    """A rich progress bar of runs on stderr, advanced chunk by chunk; silent under --json."""

    def __init__(self, quiet: bool, total: int, done: int):
        self.quiet, self.total, self.done = quiet, total, done

    def __enter__(self):
        if self.quiet:
            return lambda result: None
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bar = Progress(TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console,
                            transient=True)
        self.bar.start()
        task = self.bar.add_task("runs", total=self.total, completed=self.done)
        return lambda result: self.bar.advance(task, len(result.records))

    def __exit__(self, *exc):
        if not self.quiet:
            self.bar.stop()
        return False


def _write_worst(job, records: list[dict], directory: Path, spec: str, map_path: str | None, inputs) -> dict[int, str]:
    """Each worst run as a scenario file, and the controller they ran, so a replay is exact."""
    from semplan.campaign.driver import replay_scenario

    try:
        directory.mkdir(exist_ok=True)  # the folder of the worst runs, never its parents
    except OSError as exc:
        raise SemplanError(f"cannot make the folder {directory} for the worst runs: {exc.strerror or exc}") from None
    controller = directory / job.controller.file_name
    _replaceable(controller, job.controller.mark)
    write_output(controller, job.controller.text(), inputs)
    written = {}
    for record in records:
        path = directory / f"run-{record['run']:06d}.yaml"
        command = ["semplan", "simulate", spec, *(["--map", map_path] if map_path else []), "--scenario", str(path),
                   "--controller", str(controller), "--seed", str(job.seed), "--steps", str(job.steps),
                   "--sync", job.sync, "--samples", str(job.samples), *([] if job.reenter else ["--no-reenter"]),
                   *([] if job.goal_order == GOAL_ORDERS[0] else ["--goal-order", job.goal_order])]
        _replaceable(path, "of a semplan campaign")
        write_output(path, replay_scenario(job, record, shlex.join(command)), inputs)
        written[record["run"]] = str(path)
    return written


def _replaceable(path: Path, mark: str) -> None:
    """A file in the worst-runs folder is replaced only if an earlier campaign wrote it."""
    try:
        head = path.read_text(encoding="utf-8", errors="replace")[:300] if path.exists() else None
    except OSError:
        head = ""
    if head is not None and mark not in head:
        raise SemplanError(f"refusing to replace {path}: a campaign did not write it; choose another --worst-dir")


def _timing(result) -> dict:
    computed = result.computed
    return {
        "wall_seconds": round(result.wall_seconds, 3),
        "computed_runs": computed,
        "runs_per_second": computed / result.wall_seconds if computed and result.wall_seconds else 0.0,
        "worker_setup_seconds": round(result.setup_seconds, 3),
        "cost_per_run_ms": {k: round(1000 * v / computed, 3) for k, v in result.costs.items()} if computed else {},
    }
