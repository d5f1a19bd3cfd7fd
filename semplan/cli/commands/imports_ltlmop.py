"""``semplan import ltlmop``: an LTLMoP project as a semplan spec and floorplan (docs/migrating-from-ltlmop.md)."""

from __future__ import annotations

from pathlib import Path

import click

from semplan.cli.common import console, emit_json, json_option, user_errors


def register(main: click.Group, check: click.Group) -> None:
    import_group = main.commands["import"]  # made by the imports module, which loads first

    @import_group.command("ltlmop")
    @click.argument("project", metavar="PROJECT.spec", type=click.Path(dir_okay=False))
    @click.option("-o", "--output", "out_dir", default=".", show_default=True, type=click.Path(file_okay=False),
                  help="Folder for NAME.spec and NAME.yaml (its last part is made if missing).")
    @click.option("--scale", type=click.FloatRange(min=0, min_open=True), default=None, metavar="M",
                  help="Metres per pixel of LTLMoP's map (default 0.01: a 500-pixel room is 5 m).")
    @click.option("--force", is_flag=True, help="Replace NAME.spec and NAME.yaml if they exist.")
    @json_option
    @user_errors
    def ltlmop(project, out_dir, scale, force, as_json):
        """Write DIR/NAME.spec and DIR/NAME.yaml from the LTLMoP project PROJECT.spec and its regions file.

        Each sentence is kept as a comment above its translation, which reads as LTLMoP reads it
        (timing: ltlmop), so `semplan check realizability DIR/NAME.spec` gives LTLMoP's verdict. A sentence
        that cannot be translated is an error at its line (exit 2); nothing is written then.
        """
        from semplan.cli.outputs import OutputFiles
        from semplan.errors import SemplanError
        from semplan.importers.ltlmop import DEFAULT_SCALE, import_project

        result = import_project(project, scale or DEFAULT_SCALE)
        folder = Path(out_dir)
        if not folder.is_dir():
            if not folder.parent.is_dir():
                raise SemplanError(f"cannot make {folder}: {folder.parent} is no folder")
            folder.mkdir()
        targets = {"spec": folder / f"{result.name}.spec", "map": folder / f"{result.name}.yaml"}
        existing = [str(p) for p in targets.values() if p.exists()]
        if existing and not force:
            raise SemplanError(f"refusing to overwrite {', '.join(existing)}: give --force to replace, or -o another folder")
        outputs = OutputFiles({k: str(p) for k, p in targets.items()}, protected=[project])
        outputs.write({str(targets["spec"]): result.spec_text, str(targets["map"]): result.map_text})
        if as_json:
            emit_json({"spec": str(targets["spec"]), "map": str(targets["map"]), "regions": result.regions,
                       "notes": result.notes})
        else:
            console.print(f"wrote {targets['spec']} and {targets['map']} ({len(result.regions)} regions)", markup=False)
            for note in result.notes:
                console.print(f"note: {note}", markup=False)
