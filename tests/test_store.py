"""qvm.store: Parquet with units in the field metadata, atomic writes."""

import os
import stat

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from qvm.road import paper_road
from qvm.solve import simulate
from qvm.store import concat_tables, read_table, read_units, write_table
from qvm.vehicle.parameters import LAJQI2012

# docs/design.md, section 2: time-series columns and their SI units
DESIGN_UNITS = {
    "t": "s",
    "z_r": "m",
    "z_u": "m",
    "z_s": "m",
    "v_u": "m/s",
    "v_s": "m/s",
    "a_u": "m/s^2",
    "a_s": "m/s^2",
    "f_tire": "N",
    "f_z": "N",
    "travel": "m",
}


@pytest.fixture(scope="module")
def timeseries():
    return simulate(LAJQI2012, paper_road(), 40, dt=1e-3, duration=3.0).to_frame(run=0)


def test_timeseries_round_trip_with_design_units(tmp_path, timeseries):
    path = write_table(timeseries, tmp_path / "v40.parquet")
    assert path == tmp_path / "v40.parquet"
    assert list(timeseries.columns) == list(DESIGN_UNITS)
    assert read_units(path) == DESIGN_UNITS
    pd.testing.assert_frame_equal(read_table(path), timeseries, check_exact=True)


def test_metrics_and_parameters_have_units(tmp_path):
    frame = simulate(LAJQI2012, paper_road(), 10, dt=1e-3, duration=1.0, keep_states=False).metrics_frame()
    frame.insert(0, "speed_kmh", 10.0)
    units = read_units(write_table(frame, tmp_path / "metrics.parquet"))
    assert units == {
        "speed_kmh": "km/h",
        "k_s": "N/m",
        "c_d": "N*s/m",
        "k_t": "N/m",
        "m_s": "kg",
        "m_u": "kg",
        "peak_body_acc": "m/s^2",
        "rms_body_acc": "m/s^2",
        "peak_tire_force": "N",
        "min_tire_force": "N",
        "max_travel": "m",
        "contact_loss_s": "s",
        "contact_loss_events": "1",
        "max_compression": "m",
        "max_extension": "m",
        "peak_dlc": "1",
    }


def test_column_without_a_known_unit_is_refused(tmp_path):
    frame = pd.DataFrame({"t": [0.0, 1.0], "wheel_speed": [1.0, 2.0]})
    target = tmp_path / "x.parquet"
    with pytest.raises(KeyError, match="column 'wheel_speed' has no unit"):
        write_table(frame, target)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_units_argument_adds_and_overrides(tmp_path):
    frame = pd.DataFrame({"t": [0.0, 1.0], "wheel_speed": [1.0, 2.0]})
    path = write_table(frame, tmp_path / "x.parquet", units={"wheel_speed": "rad/s", "t": "ms"})
    assert read_units(path) == {"t": "ms", "wheel_speed": "rad/s"}


def test_schema_metadata_is_stored(tmp_path, timeseries):
    path = write_table(timeseries, tmp_path / "x.parquet", metadata={"vehicle": "Lajqi", "speed_kmh": 40})
    metadata = pq.read_schema(path).metadata
    assert metadata[b"vehicle"] == b"Lajqi"
    assert metadata[b"speed_kmh"] == b"40"


def test_write_creates_missing_folders(tmp_path, timeseries):
    path = write_table(timeseries.head(3), tmp_path / "a" / "b" / "x.parquet")
    assert len(read_table(path)) == 3


def _write_half_then_fail(table, where, **kwargs):
    """Stands in for pyarrow.parquet.write_table: writes half a file, then raises."""
    with open(where, "wb") as fh:
        fh.write(b"PAR1" + b"\0" * 100)
    raise OSError("disk full (simulated)")


def test_failed_write_leaves_no_file(tmp_path, timeseries, monkeypatch):
    monkeypatch.setattr(pq, "write_table", _write_half_then_fail)
    target = tmp_path / "x.parquet"
    with pytest.raises(OSError, match="disk full"):
        write_table(timeseries, target)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind either


def test_failed_write_leaves_an_existing_file_untouched(tmp_path, timeseries, monkeypatch):
    target = write_table(timeseries, tmp_path / "x.parquet")
    before = target.read_bytes()
    monkeypatch.setattr(pq, "write_table", _write_half_then_fail)
    with pytest.raises(OSError, match="disk full"):
        write_table(timeseries.head(5), target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["x.parquet"]
    monkeypatch.undo()
    pd.testing.assert_frame_equal(read_table(target), timeseries)


def _record_fsync_and_replace(monkeypatch):
    """Record, in order, each fsync (the inode it flushed, and whether a folder) and os.replace."""
    calls = []
    fsync, replace = os.fsync, os.replace

    def recording_fsync(fd):
        info = os.fstat(fd)
        calls.append(("fsync", info.st_ino, stat.S_ISDIR(info.st_mode)))
        fsync(fd)

    def recording_replace(src, dst):
        calls.append(("replace", os.stat(src).st_ino, os.fspath(dst)))
        replace(src, dst)

    monkeypatch.setattr(os, "fsync", recording_fsync)
    monkeypatch.setattr(os, "replace", recording_replace)
    return calls


def _write_with_table_writer(frame, path):
    from qvm.store import TableWriter

    with TableWriter(path) as out:
        out.write(frame)


@pytest.mark.parametrize("write", [write_table, _write_with_table_writer], ids=["write_table", "TableWriter"])
def test_file_is_fsynced_before_the_rename_and_the_folder_after(tmp_path, timeseries, monkeypatch, write):
    # the order that survives a power loss: data on disk, then the name, then the name on disk
    calls = _record_fsync_and_replace(monkeypatch)
    target = tmp_path / "sub" / "x.parquet"
    write(timeseries.head(5), target)
    file_inode, folder_inode = target.stat().st_ino, target.parent.stat().st_ino
    assert calls == [
        ("fsync", file_inode, False),
        ("replace", file_inode, os.fspath(target)),
        ("fsync", folder_inode, True),
    ]


def test_failed_fsync_leaves_no_file(tmp_path, timeseries, monkeypatch):
    def failing_fsync(fd):
        raise OSError("I/O error (simulated)")

    monkeypatch.setattr(os, "fsync", failing_fsync)
    with pytest.raises(OSError, match="I/O error"):
        write_table(timeseries.head(5), tmp_path / "x.parquet")
    assert list(tmp_path.iterdir()) == []


def test_overwrite_replaces_the_file(tmp_path, timeseries):
    target = write_table(timeseries, tmp_path / "x.parquet")
    write_table(timeseries.head(7), target)
    assert len(read_table(target)) == 7
    assert [p.name for p in tmp_path.iterdir()] == ["x.parquet"]


def test_written_file_has_the_permissions_of_a_normal_file(tmp_path, timeseries):
    umask = os.umask(0)
    os.umask(umask)
    path = write_table(timeseries.head(3), tmp_path / "x.parquet")
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_read_units_of_a_file_without_units_is_empty(tmp_path):
    path = tmp_path / "plain.parquet"
    pd.DataFrame({"a": np.arange(3.0)}).to_parquet(path)
    assert read_units(path) == {"a": ""}


def test_table_writer_appends_batches_as_row_groups(tmp_path):
    import pyarrow.parquet as pq

    from qvm.store import TableWriter

    path = tmp_path / "series.parquet"
    with TableWriter(path, metadata={"tire": "linear"}) as out:
        for lo in (0, 3, 6):
            out.write({"sample": np.arange(lo, lo + 3), "z_s": np.linspace(0, 1, 3).astype(np.float32)})
        assert not path.exists()  # nothing under the final name before the block ends
    frame = read_table(path)
    assert frame["sample"].tolist() == list(range(9))
    assert pq.ParquetFile(path).metadata.num_row_groups == 3
    assert read_units(path)["z_s"] == "m"
    assert pq.read_schema(path).metadata[b"tire"] == b"linear"


def test_table_writer_leaves_nothing_when_interrupted(tmp_path):
    from qvm.store import TableWriter

    path = tmp_path / "series.parquet"
    write_table({"sample": np.arange(2)}, path)  # an earlier complete file stays as it was
    with pytest.raises(RuntimeError, match="killed"):
        with TableWriter(path) as out:
            out.write({"sample": np.arange(5)})
            raise RuntimeError("killed mid-chunk")
    assert read_table(path)["sample"].tolist() == [0, 1]
    assert list(tmp_path.iterdir()) == [path]
    with pytest.raises(ValueError, match="no batch was written"):
        with TableWriter(tmp_path / "empty.parquet"):
            pass
    assert not (tmp_path / "empty.parquet").exists()


def test_table_writer_takes_an_empty_batch(tmp_path):
    from qvm.store import TableWriter

    with TableWriter(tmp_path / "none.parquet", metadata={"decimate": 0}) as out:
        out.write({"sample": np.empty(0, np.int64)})  # a metrics-only chunk's series part
    assert read_table(tmp_path / "none.parquet").empty


def test_stacked_parts_are_the_table_one_write_of_every_row_gives(tmp_path, timeseries):
    frame = timeseries.assign(tire=np.where(np.arange(len(timeseries)) < 1000, "linear", "liftoff"))
    whole = write_table(frame, tmp_path / "whole.parquet", units={"tire": ""}, metadata={"decimate": 20})
    parts = [
        write_table(part, tmp_path / f"{tire}.parquet", units={"tire": ""}, metadata={"decimate": 20})
        for tire, part in frame.groupby("tire", sort=False)
    ]
    stacked = concat_tables(parts, tmp_path / "stacked.parquet")
    assert pq.read_table(stacked).equals(pq.read_table(whole), check_metadata=True)
    assert read_units(stacked) == read_units(whole) and read_units(stacked)["f_z"] == "N"


def test_parts_of_different_columns_are_not_stacked(tmp_path, timeseries):
    one = write_table(timeseries.head(5), tmp_path / "one.parquet")
    other = write_table(timeseries.head(5).drop(columns="f_z"), tmp_path / "other.parquet")
    with pytest.raises(Exception, match="[Ss]chema"):
        concat_tables([one, other], tmp_path / "stacked.parquet")
    assert not (tmp_path / "stacked.parquet").exists()
