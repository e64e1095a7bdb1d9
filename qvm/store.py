"""Parquet tables with units in the schema: every field carries ``unit`` in its metadata.

Writes are atomic and durable: a table is written to a temporary file beside its target,
flushed to disk, renamed over the target and the rename flushed, so neither a killed writer nor
a power loss leaves a file that looks complete but is not.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from qvm.measures.columns import CHANNEL_UNITS, METRIC_UNITS, RIDE_METRIC_UNITS
from qvm.vehicle.parameters import PARAMETER_UNITS

__all__ = ["UNITS", "write_table", "TableWriter", "concat_tables", "read_table", "read_units", "atomic_path"]

# unit of every column name the project writes; "1" for dimensionless, "" for labels
UNITS = {
    **CHANNEL_UNITS,
    **METRIC_UNITS,
    **RIDE_METRIC_UNITS,
    **PARAMETER_UNITS,
    "speed_kmh": "km/h",
    "value": "",  # unit of the varied parameter, see `parameter`
    "parameter": "",
    "level": "",
    "sample": "",
    "run": "",
    "case": "",
    "method": "",
    "tire": "",
    "metric": "",
    "parameter_i": "",
    "parameter_j": "",
    "n_base": "1",
    "S1": "1",
    "S1_conf": "1",
    "ST": "1",
    "ST_conf": "1",
    "S2": "1",
    "S2_conf": "1",
}


_DICTIONARY_FLOATS = {"t", "speed_kmh", "value", *PARAMETER_UNITS}


def _schema_with_units(table: pa.Table, units: dict[str, str]) -> pa.Schema:
    fields = []
    for f in table.schema:
        unit = units.get(f.name, UNITS.get(f.name))
        if unit is None:
            raise KeyError(
                f"column '{f.name}' has no unit; pass units={{'{f.name}': ...}} or add it to qvm.store.UNITS"
            )
        fields.append(f.with_metadata({**(f.metadata or {}), b"unit": unit.encode()}))
    return pa.schema(fields, metadata=table.schema.metadata)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class atomic_path:
    """Context manager yielding a temporary path that replaces ``path`` on success only.

    On success the temporary file's data are fsynced before the rename and the folder's entry
    after it: without the first, a power loss after the rename can leave ``path`` naming a file
    whose blocks never reached the disk; without the second, the rename itself may be lost.
    """

    def __init__(self, path):
        self.path = Path(path)

    def __enter__(self) -> Path:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent)
        # mkstemp makes the file 0600; give it the mode a plain open() would (0666 less umask)
        os.fchmod(fd, 0o666 & ~_umask())
        os.close(fd)
        self.tmp = Path(tmp)
        return self.tmp

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self.tmp.unlink(missing_ok=True)
            return False
        try:
            _fsync(self.tmp)
            os.replace(self.tmp, self.path)
        except BaseException:
            self.tmp.unlink(missing_ok=True)
            raise
        _fsync(self.path.parent)
        return False


def _fsync(path: Path) -> None:
    """Flush a file's data, or a folder's entries, to the disk."""
    if path.is_dir() and not hasattr(os, "O_DIRECTORY"):
        return  # Windows cannot open a folder; NTFS journals the rename itself
    # read-only is enough: fsync flushes the file (or folder), whatever the descriptor's mode
    fd = os.open(path, os.O_RDONLY | (os.O_DIRECTORY if path.is_dir() else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _prepare(frame, units, metadata) -> pa.Table:
    """Arrow table of ``frame`` with units (and ``metadata``) in its schema."""
    if isinstance(frame, pd.DataFrame):
        table = pa.Table.from_pandas(frame, preserve_index=False)
    else:
        table = pa.table(frame)
    schema = _schema_with_units(table, units or {})
    if metadata:
        schema = schema.with_metadata(
            {**(schema.metadata or {}), **{k.encode(): str(v).encode() for k, v in metadata.items()}}
        )
    # columns without nulls are declared non-nullable: no definition levels to write or read
    schema = pa.schema(
        [f.with_nullable(table.column(f.name).null_count > 0) for f in schema], metadata=schema.metadata
    )
    return table.cast(schema)


def _write_options(schema: pa.Schema) -> dict:
    # floats that vary sample to sample compress best split by byte; labels, integers and the
    # time column (the same grid repeated for every run) compress best as dictionaries. Min/max
    # statistics are kept for the columns one filters on, not for the signals.
    floats = [f.name for f in schema if pa.types.is_floating(f.type) and f.name not in _DICTIONARY_FLOATS]
    others = [f.name for f in schema if f.name not in floats]
    return {
        # LZ4 (LZ4_RAW in the file): a float32 series part writes in 25 % less CPU than with
        # zstd's fastest level and 40 % less than zstd level 1, for files 4 % larger
        "compression": "lz4",
        "use_dictionary": others,
        "use_byte_stream_split": floats,
        "write_statistics": others,
    }


def write_table(frame, path, *, units: dict[str, str] | None = None, metadata=None) -> Path:
    """Write a table to Parquet with a ``unit`` on every field, atomically.

    Parameters
    ----------
    frame : DataFrame or dict of str to 1-D array
    path : path-like
    units : dict, optional
        Units of columns not in :data:`UNITS` (or overriding it).
    metadata : dict of str to str, optional
        Extra key/value pairs for the schema metadata.
    """
    table = _prepare(frame, units, metadata)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, **_write_options(table.schema))
    return Path(path)


class TableWriter:
    """Write a Parquet file batch by batch (one row group each), atomically.

    For tables too large to hold at once: memory stays at one batch. The file appears under
    ``path`` only when the ``with`` block ends without an exception; every batch must have the
    columns and types of the first.

    >>> with TableWriter("series.parquet", metadata={"tire": "linear"}) as out:  # doctest: +SKIP
    ...     for batch in batches:
    ...         out.write(batch)
    """

    def __init__(self, path, *, units: dict[str, str] | None = None, metadata=None):
        self.path = Path(path)
        self.units, self.metadata = units, metadata
        self._atomic = atomic_path(self.path)
        self._writer = None

    def __enter__(self) -> TableWriter:
        self._tmp = self._atomic.__enter__()
        return self

    def write(self, frame):
        """Append ``frame`` (DataFrame or dict of str to 1-D array) as one row group."""
        table = _prepare(frame, self.units, self.metadata)
        if self._writer is None:
            self._schema = table.schema
            self._writer = pq.ParquetWriter(self._tmp, self._schema, **_write_options(self._schema))
        elif not table.schema.equals(self._schema, check_metadata=False):
            # a column that is nullable in one batch only would otherwise make the schemas differ
            table = table.cast(self._schema)
        self._writer.write_table(table, row_group_size=max(table.num_rows, 1))  # 0 is refused

    def __exit__(self, exc_type, exc, tb):
        try:
            if self._writer is not None:
                self._writer.close()
            elif exc_type is None:
                raise ValueError(f"{self.path}: no batch was written")
        except BaseException:
            self._atomic.__exit__(*sys.exc_info())
            raise
        return self._atomic.__exit__(exc_type, exc, tb)


def concat_tables(paths, path) -> Path:
    """Stack Parquet files of one schema into one, in the order given, atomically.

    The fields keep their units and the schema its metadata: the result is the table one
    :func:`write_table` of all the rows would have written. Files whose schemas differ are
    refused (``pyarrow.lib.ArrowInvalid``).
    """
    table = pa.concat_tables([pq.read_table(p) for p in paths]).combine_chunks()
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, **_write_options(table.schema))
    return Path(path)


def read_table(path, columns=None, filters=None) -> pd.DataFrame:
    """Read a Parquet file or partitioned dataset into a DataFrame."""
    return pq.read_table(path, columns=columns, filters=filters).to_pandas()


def read_units(path) -> dict[str, str]:
    """Units stored in the field metadata of a Parquet file."""
    schema = pq.read_schema(path)
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}
