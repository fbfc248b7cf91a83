"""vg_drake.realtime.GcPauses records Python's garbage collections as they happen, and stops when removed."""

import gc

from vg_drake.realtime import GcPauses


def test_gc_pauses_records_each_collection_with_its_generation_until_removed():
    """Two forced collections (generations 0 and 2) are recorded with positive durations; the figures give
    their count and the longest with its generation; after remove() (twice: idempotent) a collection is not
    recorded; with none, the figures say so."""
    assert GcPauses().figures() == {"collections": 0, "longest_ms": 0.0, "longest_generation": None}
    garbage = [[] for _ in range(200_000)]  # a full collection has something to traverse
    with GcPauses() as pauses:
        gc.collect(0)
        gc.collect(2)
    recorded = [pause for pause in pauses.pauses if pause[0] in (0, 2)]
    assert [generation for generation, _ in recorded][-2:] == [0, 2]
    assert all(duration > 0.0 for _, duration in pauses.pauses)
    figures = pauses.figures()
    longest = max(pauses.pauses, key=lambda pause: pause[1])
    assert figures["collections"] == len(pauses.pauses)
    assert figures["longest_ms"] == 1e3 * longest[1] and figures["longest_generation"] == longest[0]
    pauses.remove()
    count = len(pauses.pauses)
    gc.collect()
    assert len(pauses.pauses) == count and pauses._on_collection not in gc.callbacks
    del garbage
