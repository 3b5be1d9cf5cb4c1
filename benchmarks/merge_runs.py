"""Merge navigation results or studies run in chunks of consecutive seeds into one result.

    python benchmarks/merge_runs.py OUT.json CHUNK.json ... [--plot OUT.png]

A long experiment can run as several of ``--runs N --seed S`` with S = 0, N, 2N, ...; run r of
the chunk with seed S has seed S + r - 1, so the chunks together are runs 1.. with seeds 0..,
as one experiment's would be. Between places (``--goals random``) each run's start and goal come
from its own seed too, so the chunks are exactly that experiment; on one path the random starts
differ from one long experiment's (each chunk draws its own sequence). The chunks must be of
one world, embodiment, tree and environment (package versions), and their seeds consecutive.
A study's chunks (``experiment occlusion|kidnapped|... --goals random``) must also be of the same
values; each value's runs are joined as the runs of one experiment. Writes the merged result (runs
renumbered, statistics recomputed), its per-run table beside it (``OUT.runs.csv``) and, with
``--plot``, its figure.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtm_bt.experiments import studies  # noqa: E402
from vtm_bt.experiments.navigation import plot, summarise  # noqa: E402
from vtm_bt.experiments.runs_table import runs_csv  # noqa: E402

SAME = ("experiment", "world", "embodiment", "tree", "goals", "environment")
SAME_IN_STUDIES = ("study", "values", "mode")


def merge(chunks: list[dict]) -> dict:
    """One result from chunks of consecutive seeds (see the module docstring).

    Raises:
        ValueError: chunks of different settings, or seeds that do not follow on.
    """
    chunks = sorted(chunks, key=lambda c: c["seed"])
    first = chunks[0]
    same = SAME + (SAME_IN_STUDIES if "study" in first else ())
    for c in chunks[1:]:
        if any(c.get(k) != first.get(k) for k in same):
            raise ValueError(f"chunks differ in {[k for k in same if c.get(k) != first.get(k)]}")
    seed, runs = first["seed"], 0
    for c in chunks:
        if c["seed"] != seed + runs:
            raise ValueError(f"a chunk of seed {c['seed']} does not follow seed "
                             f"{seed + runs - 1}")
        runs += c["runs"]
    merged = _merged_study(chunks) if "study" in first else _merged_runs(chunks)
    merged["chunks"] = [{"seed": c["seed"], "runs": c["runs"], "successes": c["successes"]}
                        for c in chunks]
    if all("wall_time_s" in c for c in chunks):
        merged["wall_time_s"] = round(sum(c["wall_time_s"] for c in chunks), 1)
    return merged


def _joined(details: list[list[dict]]) -> list[dict]:
    """The runs of consecutive chunks as one experiment's, numbered 1.. again."""
    rows = [r for detail in details for r in detail]
    return [{**r, "run": i + 1} for i, r in enumerate(rows)]


def _merged_runs(chunks: list[dict]) -> dict:
    detail = _joined([c["runs_detail"] for c in chunks])
    stats = summarise(detail)
    first = chunks[0]
    merged = {**first, "runs_detail": detail, "baselines": {},
              **{k: stats[k] for k in ("runs", "successes", "rate", "ci_low", "ci_high")}}
    merged["summary"] = {**first["summary"], "convergence": stats["rate"],
                         **{k: stats[k] for k in ("mean_steps_successful",
                                                  "mean_sim_minutes_successful",
                                                  "mean_wall_seconds")}}
    if all("replans" in r for r in detail):
        merged["summary"]["mean_replans"] = round(
            sum(r["replans"] for r in detail) / len(detail), 2)
    return merged


def _merged_study(chunks: list[dict]) -> dict:
    first = chunks[0]
    keys = [f"{v:g}" for v in first["values"]]
    per_value = {k: _joined([c["runs_detail"][k] for c in chunks]) for k in keys}
    runs = sum(c["runs"] for c in chunks)
    curve = studies.study_curve([r for k in keys for r in per_value[k]],
                                tuple(first["values"]), runs)
    merged = {**first, "runs": runs, **curve, "baselines": {}}
    if "mean_replans" in first:
        merged["mean_replans"] = [round(sum(r["replans"] for r in rows) / len(rows), 2)
                                  for rows in per_value.values()]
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
        figure = studies.plot(merged) if "study" in merged else plot(merged)
        figure.savefig(args.plot, dpi=110, bbox_inches="tight")
    if "study" in merged:
        print(f"{merged['study']}: " + ", ".join(
            f"{v:g}: {s}/{merged['runs']} [{lo:.3f}, {hi:.3f}]" for v, s, lo, hi in zip(
                merged["values"], merged["successes"], merged["ci_low"], merged["ci_high"],
                strict=True)) + f" -> {args.output}")
    else:
        print(f"{merged['successes']}/{merged['runs']} runs, [{merged['ci_low']:.3f}, "
              f"{merged['ci_high']:.3f}] -> {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
