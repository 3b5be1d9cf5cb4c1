"""Benchmark: Detect of one 640x480 frame against N object models, merged index vs per model.

    python benchmarks/detect.py --models 100,431,2000 --features sift@0.5,orb --json OUT

For every feature spec (``NAME`` or ``NAME@SCALE``: the backend run on images resized by SCALE)
it builds N models from seeded synthetic training images (200 textured posters, each seen from
several random perspectives, so neighbouring models overlap as training images along a path
do), then times in the same process, as medians of repeated runs:

- ``extract_ms``: feature extraction of the query frame alone;
- ``merged_ms``: Detector.detect_frame with one ModelBank over all models (extraction +
  matching + RANSAC verification + properties);
- ``per_model_ms``: the same with the thesis' way, one matcher per model searched in turn.

Writes {"results": [{"models", "features", "extract_ms", "merged_ms", "per_model_ms",
"speedup", "detected", "expected"}, ...]} and prints a table. Goals: at 431 models merged at
least 10x faster than per model and at most 33 ms; at 2000 at most twice the 431 time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable, Collection, Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from vtm_bt.geometry import (
    Pose,  # noqa: E402
    focal_length_px,  # noqa: E402
)
from vtm_bt.vision.detector import Detector, build_models  # noqa: E402
from vtm_bt.vision.features import FeatureBackend, make_backend  # noqa: E402
from vtm_bt.vision.model import Frame, ObjectModel
from vtm_bt.vision.model_bank import ModelBank, ModelMatch  # noqa: E402
from vtm_bt.world.synthetic_views import poster, random_quad, view  # noqa: E402

POSTERS = 200
SIZE = (640, 480)


class PerModelBank:
    """The thesis' matching: one matcher (a one-model ModelBank, 2-NN) per model, looped."""

    def __init__(self, models: Sequence[ObjectModel], binary: bool) -> None:
        self.binary = binary
        self.banks = [ModelBank([m], binary, k=2) for m in models]

    def match(self, descriptors: np.ndarray, keypoints: np.ndarray,
              subset: Collection[int] | None = None, min_matches: int = 7,
              verify: bool = True) -> list[ModelMatch]:
        found = [m for bank in self.banks
                 for m in bank.match(descriptors, keypoints, subset, min_matches, verify)]
        return sorted(found, key=lambda m: (-m.votes, m.model))


def training_images(count: int) -> list[tuple[np.ndarray, Pose, float]]:
    """``count`` seeded views: model i shows poster i % POSTERS from a random perspective."""
    posters = [poster(seed) for seed in range(min(count, POSTERS))]
    rng = np.random.default_rng(1)
    scales = rng.uniform(0.5, 0.9, count)
    return [(view(posters[i % POSTERS], random_quad(10_000 + i, SIZE, scales[i]), SIZE),
             Pose(0.0, 0.0, 0.0), 0.0) for i in range(count)]


def query_frame() -> Frame:
    """A new view of poster 0 on a plain wall, Nao-like camera."""
    image = view(poster(0), random_quad(99, SIZE, 0.6, 0.1), SIZE)
    return Frame(image, "top", 0.0, 0.0, focal_length_px(*SIZE, np.radians(58.0)), 0.0)


def median_ms(run: Callable[[], object], repeats: int, warm_up: bool = True) -> float:
    if warm_up:
        run()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def parse_backend(spec: str) -> FeatureBackend:
    name, _, scale = spec.partition("@")
    return make_backend(name, **({"scale": float(scale)} if scale else {}))


def bench(spec: str, counts: list[int], repeats: int, loop_repeats: int) -> list[dict]:
    backend = parse_backend(spec)
    start = time.perf_counter()
    models = build_models(training_images(max(counts)), backend)
    print(f"[{spec}] built {len(models)} models in {time.perf_counter() - start:.1f} s",
          file=sys.stderr)
    frame = query_frame()
    extract = median_ms(lambda: backend.extract(frame.image), repeats)
    rows = []
    for count in counts:
        subset = models[:count]
        merged = Detector(backend, ModelBank(subset, backend.binary))
        looped = Detector(backend, PerModelBank(subset, backend.binary))  # type: ignore[arg-type]
        found = sorted(d.model for d in merged.detect_frame(frame))
        rows.append({
            "models": count, "features": spec, "extract_ms": round(extract, 2),
            "merged_ms": round(median_ms(lambda m=merged: m.detect_frame(frame), repeats), 2),
            "per_model_ms": round(median_ms(lambda m=looped: m.detect_frame(frame),
                                            loop_repeats, warm_up=False), 2),
            "detected": found,
            "expected": [i for i in range(0, count, POSTERS)],
            "keypoints_per_model": round(float(np.mean([len(m.keypoints) for m in subset])), 1),
        })
        rows[-1]["speedup"] = round(rows[-1]["per_model_ms"] / rows[-1]["merged_ms"], 1)
        print(json.dumps(rows[-1]), file=sys.stderr)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", default="100,431,2000",
                        help="comma-separated model counts (default 100,431,2000)")
    parser.add_argument("--features", default="sift@0.5,orb",
                        help="comma-separated NAME or NAME@SCALE (default sift@0.5,orb; full-size "
                             "sift adds about 1.5 min, kaze about 5 min: 0.04 and 0.12 s a model)")
    parser.add_argument("--repeats", type=int, default=9, help="runs per merged timing")
    parser.add_argument("--loop-repeats", type=int, default=3, help="runs per per-model timing")
    parser.add_argument("--json", type=Path, help="write the results here")
    args = parser.parse_args(argv)
    counts = sorted({int(n) for n in args.models.split(",")})
    results = [row for spec in args.features.split(",")
               for row in bench(spec.strip(), counts, args.repeats, args.loop_repeats)]
    print(f"{'features':<10} {'models':>6} {'extract':>8} {'merged':>8} {'per-model':>10} "
          f"{'speedup':>7}  detected")
    for r in results:
        print(f"{r['features']:<10} {r['models']:>6} {r['extract_ms']:>8.1f} "
              f"{r['merged_ms']:>8.1f} {r['per_model_ms']:>10.1f} {r['speedup']:>7.1f}  "
              f"{r['detected']} (expected {r['expected']})")
    if args.json:
        args.json.write_text(json.dumps({"results": results}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
