"""Regenerate the stored reference trajectory of the closed-loop regression test.

tests/test_mission.py compares a fresh run of the mission described in
``tests/data/regression_mission.json`` with ``tests/data/regression_mission.npz``; it never
writes that file. When a change of behaviour is intended, run this script, look at what moved
(it prints the largest change of each field against the stored file), and commit the new file
with the change that explains it::

    python scripts/regenerate_golden.py            # rewrites tests/data/regression_mission.npz
    python scripts/regenerate_golden.py --out x.npz  # writes elsewhere, the stored file kept
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
SPEC = DATA / "regression_mission.json"
REFERENCE = DATA / "regression_mission.npz"
FIELDS = ("t", "x", "y", "yaw", "v", "w")


def run(spec_path: Path = SPEC) -> dict[str, np.ndarray]:
    """The mission of ``spec_path`` (a world and simulate's options), its trajectory by field."""
    from mwnav import GridWorld, simulate

    spec = json.loads(spec_path.read_text())
    result = simulate(GridWorld.from_json(json.dumps(spec["world"])), **spec["simulate"])
    return {k: np.asarray(getattr(result.trajectory, k)) for k in FIELDS}


def changes(new: dict[str, np.ndarray], old_path: Path) -> list[str]:
    """One line per field: how far the new trajectory is from the stored one."""
    if not old_path.is_file():
        return [f"no stored trajectory at {old_path}"]
    old = np.load(old_path)
    if len(old["t"]) != len(new["t"]):
        return [f"ticks: {len(old['t'])} stored, {len(new['t'])} now"]
    return [f"{k}: largest change {np.abs(new[k] - old[k]).max():.3g}" for k in FIELDS]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REFERENCE, help="the .npz to write")
    args = parser.parse_args(argv)
    if args.out.suffix != ".npz" or args.out.is_dir() or not args.out.parent.is_dir():
        parser.error(f"--out {args.out}: give a .npz file in an existing folder")
    new = run()
    for line in changes(new, REFERENCE):
        print(line)
    np.savez_compressed(args.out, **new)
    print(f"wrote {args.out} ({len(new['t'])} ticks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
