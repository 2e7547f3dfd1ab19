"""The Ray backend of ``litpipe.batch``: Ray Data over the inputs, ``map_batches`` with an
actor class that keeps its renderer; the actors write the files and return only rows."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Tuple

import numpy as np

from . import _litpipe


class _Renderer:
    """One Ray actor: one renderer, kept for every batch the actor is given."""

    def __init__(self, out: str, settings: Dict[str, Any], cwd: str) -> None:
        if os.path.isdir(cwd):
            os.chdir(cwd)  # relative inputs mean what they meant to the driver
        self.out = out
        self.renderer = _litpipe._BatchRenderer(workers=1, write_results=False, **settings)

    def __call__(self, batch: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        items = [(str(p), str(n)) for p, n in zip(batch["input"], batch["name"])]
        lines, _totals = self.renderer.run(items, self.out)
        if len(lines) != len(items):
            raise RuntimeError("litpipe: a Ray worker was stopped before its batch finished")
        return {"index": np.asarray(batch["index"]), "row": np.array(lines, dtype=object)}


def run(
    items: List[Tuple[str, str]],
    out: str,
    settings: Dict[str, Any],
    workers: int,
    batch_size: int,
) -> List[Dict[str, Any]]:
    try:
        import ray
        import ray.data
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise ImportError("backend='ray' needs Ray: pip install 'litpipe[ray]'") from e
    # Checks the settings here, before any actor starts, with the same messages.
    _litpipe._BatchRenderer(workers=1, write_results=False, **settings)
    if not ray.is_initialized():
        ray.init()
    os.makedirs(out, exist_ok=True)
    if not items:
        _litpipe._batch_write_results(out, [])
        return []
    actors = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    rows = [{"index": i, "input": p, "name": n} for i, (p, n) in enumerate(items)]
    blocks = max(1, min(len(rows), 4 * actors))
    ds = ray.data.from_items(rows, override_num_blocks=blocks)
    ds = ds.map_batches(
        _Renderer,
        fn_constructor_kwargs={"out": out, "settings": settings, "cwd": os.getcwd()},
        batch_size=max(1, batch_size),
        batch_format="numpy",
        concurrency=actors,
        num_cpus=1,
    )
    results = sorted(ds.take_all(), key=lambda r: int(r["index"]))
    lines = [str(r["row"]) for r in results]
    _litpipe._batch_write_results(out, lines)
    return [json.loads(line) for line in lines]
