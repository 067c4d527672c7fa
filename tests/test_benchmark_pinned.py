"""The benchmark's figures, pinned: a refactor must leave every record byte for byte as it was.

``linescan benchmark --seeds 0-1 --large 500 --json FILE`` is run once. The records it wrote
before the code was reorganised (the paper's protocol: paper-test and large-test, every metric of
that time) are picked out of it and compared with their SHA-256 and each method's share recorded
then; a few cells are pinned as literal numbers so that a failure says what moved. Records that
later features added (the ball's distance, the robot, opponent-test, the true extents' distance,
methods registered since, the other line cameras) are left out of that comparison and pinned in
their own tests. A fix that is meant to change a label must update these values and say why in
its commit.
"""

from __future__ import annotations

import hashlib
import json
from collections import defaultdict
from pathlib import Path

import pytest

from linescan.cli import main

#: SHA-256 of the pinned records as ``json.dumps(records, indent=1)`` (the command's whole file
#: before later features added records).
RECORDS_SHA256 = "ae66a9a12293bc3b0b48d319b8b58e09d62288bc4ebbaf36aeed25ada3d68462"

#: Metrics, data-set prefixes and methods that the benchmark gained after the pin was taken.
LATER_METRICS = {"distance_class", "ball_distance_error", "ball_distance_given", "robot_presence"}
LATER_DATASETS = ("opponent-test", "camera:")
LATER_METHODS = {"true-extents"}

#: Per method: (number of records, first 16 hex digits of the SHA-256 of its records as
#: ``json.dumps(records, indent=1)``), so that a failure names the method that moved.
METHOD_DIGESTS = {
    "threshold": (299, "daf3f5ca0a7ca011"),
    "threshold-std": (299, "3887998e4139d6b0"),
    "neural": (67, "22d19ae1cc0a61d0"),
    "fuzzy-v1": (299, "2d7861fa825110ee"),
    "fuzzy-v2": (299, "f573ccff416bb63d"),
    "fuzzy-v3": (299, "c0b22bf9e937b1d3"),
    "fuzzy-v1-argmax": (296, "5e9e6a34e4a329eb"),
    "fuzzy-v2-argmax": (296, "38c2f2b1c74c7a00"),
    "fuzzy-v3-argmax": (296, "608c382270733166"),
    "neuro-fuzzy": (296, "aef6adf5151ffe95"),
}

#: (method, dataset, seed) -> (ball_location %, rate's n): cells a reader can check by eye.
CELLS = {
    ("threshold", "paper-test", 0): (64.0, 78),
    ("threshold-std", "paper-test", 0): (71.0, 86),
    ("neural", "paper-test", 0): (44.0, 77),
    ("fuzzy-v2", "paper-test", 0): (85.0, 97),
    ("fuzzy-v3-argmax", "paper-test", 0): (47.0, 81),
    ("neuro-fuzzy", "paper-test", 0): (85.0, 86),
    ("fuzzy-v2", "large-test", 1000): (82.2, 459),
    ("neuro-fuzzy", "large-test", 1000): (85.4, 442),
}


@pytest.fixture(scope="module")
def pinned(tmp_path_factory) -> list[dict]:
    """The records of the pinned kinds, in the order the command wrote them."""
    out = tmp_path_factory.mktemp("pinned") / "bench.json"
    args = ["benchmark", "--seeds", "0-1", "--large", "500", "--json", str(out), "--quiet"]
    assert main(args) == 0
    return [
        r
        for r in json.loads(Path(out).read_bytes())
        if r["metric"] not in LATER_METRICS
        and not r["dataset"].startswith(LATER_DATASETS)
        and r["method"] not in LATER_METHODS
        and r["method"] in METHOD_DIGESTS
    ]


def test_each_method_s_records_are_unchanged(pinned: list[dict]) -> None:
    by_method: dict[str, list[dict]] = defaultdict(list)
    for record in pinned:
        by_method[record["method"]].append(record)
    found = {
        method: (len(records), hashlib.sha256(json.dumps(records, indent=1).encode()).hexdigest())
        for method, records in by_method.items()
    }
    moved = [
        method
        for method, (count, digest) in METHOD_DIGESTS.items()
        if method not in found or found[method][0] != count or found[method][1][:16] != digest
    ]
    assert set(found) == set(METHOD_DIGESTS)
    assert moved == []


def test_pinned_cells(pinned: list[dict]) -> None:
    records = pinned
    for (method, dataset, seed), (location, rate_n) in CELLS.items():
        cell = {
            r["metric"]: r
            for r in records
            if r["method"] == method and r["dataset"] == dataset and r["seed"] == seed
        }
        assert cell["ball_location"]["value"] == location, (method, dataset, seed)
        assert cell["rate"]["n"] == rate_n, (method, dataset, seed)


def test_the_pinned_records_are_unchanged(pinned: list[dict]) -> None:
    assert hashlib.sha256(json.dumps(pinned, indent=1).encode()).hexdigest() == RECORDS_SHA256
