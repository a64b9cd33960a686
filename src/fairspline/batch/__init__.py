"""Batch fairing: thousands of curves from files, fonts, GeoJSON and SVG, on one machine or a Dask cluster.

    import fairspline.batch as fb
    result = fb.run(["glyphs/", "DejaVuSans.ttf"], "out", options=fb.Options(tolerance=2.0))
    result = fb.run(sources, "out", client=dask.distributed.Client("tcp://10.0.0.5:8786"))

See :func:`run` (the pipeline), :mod:`.sources` (what is read), :mod:`.runs` (runs between
corners and their joins) and :mod:`.report` (Parquet, CSV and the ``index.html`` gallery), and
docs/batch.md for scaling.
"""

from __future__ import annotations

from .pipeline import ROW_FIELDS, BatchResult, Options, default_chunk_size, process_chunk, run
from .report import read_report
from .sources import Entity, SourceError, expand

__all__ = ["run", "Options", "BatchResult", "ROW_FIELDS", "process_chunk", "default_chunk_size", "read_report",
           "expand", "Entity", "SourceError"]  # fmt: skip
