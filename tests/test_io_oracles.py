"""Atomic writes: where the temporary file lives, its mode, and a target on another mount (issue 22).

A temporary file created outside the target's folder breaks every output on another file
system with a cross-device rename (EXDEV); these tests look at the temporary itself, redirect
the system temporary folder elsewhere, and emulate a rename that refuses to cross folders.
"""

import errno
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

from hemkit import io as hio


def test_the_temporary_lives_in_the_target_folder_whatever_the_system_temp_folder(tmp_path, monkeypatch):
    elsewhere = tmp_path / "system-tmp"
    elsewhere.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(elsewhere))
    target = tmp_path / "out" / "result.csv"
    target.parent.mkdir()
    with hio.atomic_target(target) as tmp:
        assert tmp.parent == target.parent
        assert tmp.name.startswith(".result.csv.") and tmp.suffix == ".csv"
        tmp.write_text("a\n1\n", encoding="utf-8")
    assert target.read_text(encoding="utf-8") == "a\n1\n"
    assert list(elsewhere.iterdir()) == [] and sorted(p.name for p in target.parent.iterdir()) == [
        "result.csv"
    ]


def test_write_csv_when_rename_cannot_cross_folders(tmp_path, monkeypatch):
    """os.replace across folders fails as on another mount; the writer must not need it."""
    real = os.replace

    def same_folder_only(src, dst):
        if Path(src).parent.resolve() != Path(dst).parent.resolve():
            raise OSError(errno.EXDEV, "Invalid cross-device link")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", same_folder_only)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    target = tmp_path / "sub" / "x.csv"
    target.parent.mkdir()
    hio.write_csv(target, ["t", "y"], np.array([[0.0, 1.0], [2.5, -1.0]]))
    assert target.read_text(encoding="utf-8").splitlines() == ["t,y", "0.0,2.5", "1.0,-1.0"]


def test_write_to_another_mount_leaves_no_stray_files(tmp_path):
    """A target on /dev/shm (tmpfs; the tests' tmp_path is on the disk), else in tmp_path."""
    base = "/dev/shm" if os.access("/dev/shm", os.W_OK) else str(tmp_path)
    folder = Path(tempfile.mkdtemp(dir=base, prefix="hemkit-io-"))
    try:
        target = folder / "y.csv"
        hio.write_csv(target, ["k"], np.arange(3.0)[None, :])
        assert target.read_text(encoding="utf-8").splitlines() == ["k", "0.0", "1.0", "2.0"]
        assert [p.name for p in folder.iterdir()] == ["y.csv"]
    finally:
        for p in folder.iterdir():
            p.unlink()
        folder.rmdir()


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_outputs_get_the_mode_a_plain_open_would(tmp_path, umask):
    old = os.umask(umask)
    try:
        out = hio.write_csv(tmp_path / "m.csv", ["a"], np.ones((1, 2)))
        plain = tmp_path / "plain"
        plain.write_text("x")
    finally:
        os.umask(old)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask == plain.stat().st_mode & 0o777


def test_read_signal_reads_a_hand_written_csv_in_any_column_order(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("value,time\n0.5,0.0\n-1.25e-3,1e-4\n3,2e-4\n", encoding="utf-8")
    got = hio.read_signal(p, ("time", "value"))
    np.testing.assert_array_equal(got["time"], [0.0, 1e-4, 2e-4])
    np.testing.assert_array_equal(got["value"], [0.5, -1.25e-3, 3.0])


def test_write_mat_round_trips_through_scipy(tmp_path):
    from scipy.io import loadmat

    a = np.array([[1.0, 2.0, 3.0]])
    out = hio.write_mat(tmp_path / "x.mat", a=a, b=np.arange(4.0))
    m = loadmat(out)
    np.testing.assert_array_equal(m["a"], a)
    np.testing.assert_array_equal(m["b"].ravel(), np.arange(4.0))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.mat"]
