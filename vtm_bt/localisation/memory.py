"""Forgetting detections not seen again for a while (thesis section 5.2).

The memory keeps the newest detection of every object model together with the driver-clock
time it was handed in; ``current(now)`` drops those seen more than ``forget_after`` seconds
before ``now``. ``now`` may lie before the last update: ``current(start of this look-around)``
with ``forget_after=0`` keeps exactly what the current look-around saw. An empty result is the
thesis' "needs more information" state (explore).
"""

from __future__ import annotations

from collections.abc import Sequence

from vtm_bt.vision.detection import Detection


class DetectionMemory:
    """The newest detection of each model, forgotten ``forget_after`` seconds after it was seen.

    Args:
        forget_after: seconds on the driver clock (>= 0); a detection exactly that old is kept.

    Raises:
        ValueError: forget_after negative.
    """

    def __init__(self, forget_after: float = 30.0) -> None:
        if forget_after < 0.0:
            raise ValueError("forget_after must be >= 0 seconds")
        self.forget_after = forget_after
        self._seen: dict[int, tuple[float, Detection]] = {}

    def update(self, detections: Sequence[Detection], now: float) -> None:
        """Remember detections seen at ``now`` (seconds); each replaces an older one of its model.

        A detection handed in with an earlier time than the remembered one of its model is
        ignored (the newer view stays).
        """
        for d in detections:
            if d.model not in self._seen or self._seen[d.model][0] <= now:
                self._seen[d.model] = (now, d)

    def current(self, now: float) -> list[Detection]:
        """Detections seen no more than ``forget_after`` seconds before ``now``, by model id.

        Older ones are dropped for good.
        """
        self._seen = {m: (t, d) for m, (t, d) in self._seen.items()
                      if now - t <= self.forget_after}
        return [self._seen[m][1] for m in sorted(self._seen)]

    def clear(self) -> None:
        """Forget everything (for a new run)."""
        self._seen.clear()
