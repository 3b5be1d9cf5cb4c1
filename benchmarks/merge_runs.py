"""Merge navigation results run in chunks of consecutive seeds into one result.

    python benchmarks/merge_runs.py OUT.json CHUNK.json ... [--plot OUT.png]

A long experiment can run as several of ``--runs N --seed S`` with S = 0, N, 2N, ...; run r of
the chunk with seed S has seed S + r - 1, so the chunks together are runs 1.. with seeds 0..,
as one experiment's would be. Between places (``--goals random``) each run's start and goal come
from its own seed too, so the chunks are exactly that experiment; on one path the random starts
differ from one long experiment's (each chunk draws its own sequence). The chunks must be of
one world, embodiment, tree and environment (package versions), and their seeds consecutive.
Writes the merged result (runs renumbered, statistics recomputed), its per-run table beside it
(``OUT.runs.csv``) and, with ``--plot``, its figure.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtm_bt.experiments.navigation import plot, summarise  # noqa: E402
from vtm_bt.experiments.runs_table import runs_csv  # noqa: E402

SAME = ("experiment", "world", "embodiment", "tree", "goals", "environment")


def merge(chunks: list[dict]) -> dict:
    """One result from chunks of consecutive seeds (see the module docstring).

    Raises:
        ValueError: chunks of different settings, or seeds that do not follow on.
    """
    chunks = sorted(chunks, key=lambda c: c["seed"])
    first = chunks[0]
    for c in chunks[1:]:
        if any(c.get(k) != first.get(k) for k in SAME):
            raise ValueError(f"chunks differ in {[k for k in SAME if c.get(k) != first.get(k)]}")
    seed, detail = first["seed"], []
    for c in chunks:
        if c["seed"] != seed + len(detail):
            raise ValueError(f"a chunk of seed {c['seed']} does not follow seed "
                             f"{seed + len(detail) - 1}")
        detail += [{**r, "run": len(detail) + i + 1} for i, r in enumerate(c["runs_detail"])]
    stats = summarise(detail)
    merged = {**first, "seed": seed, "runs_detail": detail, "baselines": {},
              **{k: stats[k] for k in ("runs", "successes", "rate", "ci_low", "ci_high")},
              "chunks": [{"seed": c["seed"], "runs": c["runs"], "successes": c["successes"]}
                         for c in chunks]}
    merged["summary"] = {**first["summary"], "convergence": stats["rate"],
                         **{k: stats[k] for k in ("mean_steps_successful",
                                                  "mean_sim_minutes_successful",
                                                  "mean_wall_seconds")}}
    if all("replans" in r for r in detail):
        merged["summary"]["mean_replans"] = round(
            sum(r["replans"] for r in detail) / len(detail), 2)
    return merged


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", type=Path)
    parser.add_argument("chunks", nargs="+", type=Path)
    parser.add_argument("--plot", type=Path)
    args = parser.parse_args(argv)
    merged = merge([json.loads(p.read_text()) for p in args.chunks])
    args.output.write_text(json.dumps(merged, indent=1) + "\n")
    args.output.with_suffix(".runs.csv").write_text(runs_csv(merged))
    if args.plot:
        plot(merged).savefig(args.plot, dpi=110, bbox_inches="tight")
    print(f"{merged['successes']}/{merged['runs']} runs, [{merged['ci_low']:.3f}, "
          f"{merged['ci_high']:.3f}] -> {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
