"""``litpipe.batch``: many meshes from many views, the engine of ``litpipe batch``.

The local backend runs the Rust engine in this process (its threads, the GIL released); the
Ray backend spreads the inputs over a Ray cluster with Ray Data, one renderer per actor.
Both write the same files, byte for byte, and the same ``results.jsonl`` (but ``seconds``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from . import _litpipe

PathLike = Union[str, "os.PathLike[str]"]


def _expand(inputs: Union[PathLike, Iterable[PathLike]]) -> List[Tuple[str, str]]:
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    return [(os.fspath(p), n) for p, n in _litpipe._batch_expand([os.fspath(p) for p in inputs])]


def batch(
    inputs: Union[PathLike, Iterable[PathLike]],
    out: PathLike,
    *,
    views: str = "orbit:12",
    aovs: Sequence[str] = (),
    workers: int = 0,
    backend: str = "local",
    width: int = 512,
    height: int = 512,
    samples: int = 4,
    alpha: bool = False,
    time_limit: Optional[float] = 600.0,
    max_triangles: Optional[int] = None,
    exr_compression: str = "rle",
    batch_size: int = 1,
) -> List[Dict[str, Any]]:
    """Renders every input from every view into ``out`` and returns the rows of
    ``out/results.jsonl`` (dicts with ``input``, ``name``, ``status``, ``error``, ``views``,
    ``seconds``), in input order. A failed input is a row with ``status == "error"``, not an
    exception; inputs already complete in ``out`` are skipped.

    ``backend="ray"`` runs on the cluster ``ray.init()`` finds (``RAY_ADDRESS``), with
    ``workers`` actors (default: the cluster's CPUs), ``batch_size`` inputs per call; it needs
    ``pip install 'litpipe[ray]'`` and files every worker can read and write.
    """
    items = _expand(inputs)
    out = os.path.abspath(os.fspath(out))
    settings: Dict[str, Any] = dict(
        views=views,
        aovs=list(aovs),
        width=width,
        height=height,
        samples=samples,
        alpha=alpha,
        time_limit=time_limit,
        exr_compression=exr_compression,
    )
    if max_triangles is not None:
        settings["max_triangles"] = max_triangles
    if backend == "local":
        renderer = _litpipe._BatchRenderer(workers=workers, write_results=True, **settings)
        lines, _totals = renderer.run(items, out)
        return [json.loads(line) for line in lines]
    if backend == "ray":
        from . import _ray

        return _ray.run(items, out, settings, workers, batch_size)
    raise ValueError(f'backend must be "local" or "ray", got {backend!r}')
