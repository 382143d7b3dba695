"""overturn: when and how agricultural tractors overturn, from Python.

The same Rust core as the ``overturn`` command: every analysis returns the
document that ``overturn <analysis> --format json`` prints (same keys, same
numbers bit for bit) as a dict.

Units are those of the documents: every key carries its unit
(``angle_deg``, ``speed_m_s``, ``force_n``, ``time_s``). Options are keyword
arguments with the names of the study file's ``options`` table: the command's
flag with the unit suffix of the documents (``--increment`` is
``increment_deg``, ``--radius`` is ``radius_m``, ``--side`` is ``side``);
their defaults are the command's. Options left out (or given as ``None``)
take the command's default.

Arrays: a JSON array of numbers is a 1-D numpy ``float64`` array, an array of
equally long arrays of numbers a 2-D one; arrays of objects, strings or mixed
items, and empty arrays, stay lists.

Example::

    import overturn
    t = overturn.Tractor.from_file("examples/reference_4wd.toml")
    doc = t.static(heading_step_deg=5.0)
    doc["sides"]["right"]["general"]["overturn_deg"]

Errors: ``InputError`` (a ``ValueError``) for invalid input, with ``key``,
``value`` and ``constraint``; ``AnalysisError`` for a numerical failure;
``InternalError`` for a bug. The GIL is released while an analysis runs, so
threads run analyses in parallel.
"""

from __future__ import annotations

import os
import sys
from typing import Any, Callable, Dict, List, Optional, Union

from ._errors import AnalysisError, InputError, InternalError, OverturnError
from ._native import Tractor, cog, option_names
from . import _native

__all__ = [
    "Tractor",
    "cog",
    "study",
    "study_bundle",
    "StudyResult",
    "option_names",
    "InputError",
    "AnalysisError",
    "InternalError",
    "OverturnError",
]

__version__ = "0.1.0"

PathLike = Union[str, "os.PathLike[str]"]


class StudyResult:
    """The outcome of a study, as ``overturn study`` writes it.

    Attributes:
        summary: the summary, a dict equal to the command's ``summary.json``
            (``None`` when a distributed run lost shards: see ``missing_cases``).
        missing_cases: case indices that no shard delivered (empty for a
            complete study).
        failed_shards: for a distributed run, each shard that failed for good:
            ``{"shard": "I/N", "cases": [...], "error": "..."}``.
        report: counts of the run (``cases``, ``computed``, ``ok``, ``invalid``,
            ``failed``) where known.
        name: the study's ``name``; ``hash``: its hash (the study and its files).
    """

    def __init__(
        self,
        parquet: bytes,
        summary: Optional[Dict[str, Any]],
        *,
        name: str = "",
        hash: str = "",
        report: Optional[Dict[str, int]] = None,
        missing_cases: Optional[List[int]] = None,
        failed_shards: Optional[List[Dict[str, Any]]] = None,
    ) -> None:
        self._parquet = bytes(parquet)
        self.summary = summary
        self.name = name
        self.hash = hash
        self.report = dict(report or {})
        self.missing_cases = list(missing_cases or [])
        self.failed_shards = list(failed_shards or [])
        self._table = None
        self._cases = None

    @property
    def complete(self) -> bool:
        """Whether every case of the study is in the table."""
        return not self.missing_cases

    def to_parquet_bytes(self) -> bytes:
        """The cases table as Parquet, the bytes of the command's ``cases.parquet``."""
        return self._parquet

    def to_arrow(self):
        """The cases table as a ``pyarrow.Table`` (the columns of ``cases.parquet``)."""
        if self._table is None:
            import pyarrow as pa
            import pyarrow.parquet as pq

            self._table = pq.read_table(pa.BufferReader(self._parquet))
        return self._table

    @property
    def cases(self):
        """The cases table as a pandas DataFrame: one row per case (``case``,
        the inputs, the outputs with their units in the column names,
        ``status``, ``message``), as ``pandas.read_parquet("cases.parquet")``."""
        if self._cases is None:
            self._cases = self.to_arrow().to_pandas()
        return self._cases

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"{len(self.missing_cases)} cases missing"
        return f"StudyResult({self.name!r}, {self.to_arrow().num_rows} rows, {state})"


def study_bundle(study: Union[PathLike, Dict[str, Any]], base_dir: Optional[PathLike] = None) -> str:
    """The study and the texts of the files it names, as one JSON string.

    ``study`` is a study file (``overturn.study.v1``; its files relative to
    it) or a dict of its keys (its files relative to ``base_dir``, default
    the working directory). The bundle is what a distributed task carries: a
    worker needs no file.
    """
    return _native.study_bundle(study, base_dir)


def _interactive() -> bool:
    if "ipykernel" in sys.modules:
        return True
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def _progress_bar(total_hint: int) -> Optional[Callable[[int, int], None]]:
    """A tqdm bar fed by ``(done, total)``, where tqdm is installed and the
    session is interactive; else None."""
    if not _interactive():
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bar = tqdm(total=total_hint, unit="case", desc="overturn study")

    def update(done: int, total: int) -> None:
        if total and bar.total != total:
            bar.total = total
        bar.update(done - bar.n)
        if total and done >= total:
            bar.close()

    update.close = bar.close  # type: ignore[attr-defined]
    return update


def study(
    study: Union[PathLike, Dict[str, Any]],
    threads: Optional[int] = None,
    progress: Union[bool, Callable[[int, int], None]] = True,
    base_dir: Optional[PathLike] = None,
) -> StudyResult:
    """Run a study in this process, as ``overturn study`` does.

    Args:
        study: a study file (``overturn.study.v1``, see docs/studies.md; the
            files it names are relative to it), or a dict of its keys (the
            files relative to ``base_dir``, default the working directory).
        threads: worker threads (default: one per core). The results do not
            depend on it.
        progress: ``True`` shows a tqdm bar where tqdm is installed and the
            session is interactive; ``False`` none; a callable is called as
            ``progress(done, total)`` about ten times a second.

    Returns:
        a :class:`StudyResult` with the command's rows (``.cases``) and its
        ``summary.json`` (``.summary``). Ctrl-C stops the run.
    """
    if not (callable(progress) or isinstance(progress, bool)):
        constraint = "must be True, False or a callable progress(done, total)"
        raise InputError(f"`progress` = {progress!r}: {constraint}", "progress", repr(progress), constraint)
    bundle = _native.study_bundle(study, base_dir)
    count, digest, name = _native.study_info(bundle)
    bar = None if callable(progress) or not progress else _progress_bar(count)
    try:
        parquet, summary, report = _native.run_study(bundle, threads, progress if callable(progress) else bar)
    finally:
        if bar is not None:  # a run that fails or is interrupted leaves no bar behind
            bar.close()
    return StudyResult(parquet, summary, name=name, hash=digest, report=report)
