"""Write benchmark instances: ``python bench/families FAMILY SIZE... -o DIR`` (slugsin, and .spec where there is one)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from families import families, write_instance  # noqa: E402


def main() -> int:
    known = families()
    parser = argparse.ArgumentParser(prog="bench/families", description=__doc__)
    parser.add_argument("family", choices=sorted(known))
    parser.add_argument("sizes", type=int, nargs="*", help="default: the sizes bench/synth.py runs")
    parser.add_argument("-o", "--output", type=Path, required=True, help="folder to write into (created if absent)")
    args = parser.parse_args()
    family = known[args.family]
    args.output.mkdir(parents=True, exist_ok=True)
    for n in args.sizes or family.sizes:
        instance = family.generate(n)
        existing = [p for p in (args.output / f"{instance.spec.name}.slugsin", args.output / f"{instance.spec.name}.spec")
                    if p.exists()]
        if existing:
            print(f"error: {existing[0]} exists; not overwriting it", file=sys.stderr)
            return 2
        print(write_instance(instance, args.output))
    return 0


if __name__ == "__main__":
    sys.exit(main())
