"""hemkit.io: one column convention, exact round trips, atomic writes, clear errors."""

import os
import stat

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hemkit as hk
from hemkit.io import atomic_target, format_rows, read_signal, write_csv, write_mat


def test_reads_what_it_writes_both_conventions(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    u = 1e6 * np.sin(t)
    write_csv(tmp_path / "a.csv", ["time_s", "field_V_per_m", "polarization_C_per_m2"], [t, u, 0.1 * t])
    d = read_signal(tmp_path / "a.csv", ("t", "u"))
    np.testing.assert_array_equal(d["t"], t)
    np.testing.assert_array_equal(d["u"], u)
    (tmp_path / "b.csv").write_text("t,u\n0,1\n1,2\n")
    assert read_signal(tmp_path / "b.csv", ("t", "u"))["u"].tolist() == [1.0, 2.0]
    # an inverse target read from a simulate.csv: its output column is the target
    y = read_signal(tmp_path / "a.csv", ("t", "y"), aliases={"y": ("polarization_C_per_m2",)})["y"]
    np.testing.assert_array_equal(y, 0.1 * t)


def test_utf8_bom_and_crlf_are_accepted(tmp_path):
    (tmp_path / "x.csv").write_bytes(b"\xef\xbb\xbft,u\r\n0,1\r\n0.5,2\r\n")
    d = read_signal(tmp_path / "x.csv", ("t", "u"))
    assert d["t"].tolist() == [0.0, 0.5] and d["u"].tolist() == [1.0, 2.0]


@pytest.mark.parametrize(
    "text,message",
    [
        ("t,u\n0,1\n0.1,abc\n", "line 3: u = 'abc' is not a number"),
        ("t,u\n0,1\n\n0.1\n", "line 4: expected 2 values, got 1"),
        ("t,u\n0,1\n0.1,inf\n", "line 3: u = 'inf' is not finite"),
        ("t,u\n0,1\n", "at least 2 data rows"),
        ("", "empty file"),
        ("a,b\n0,1\n1,2\n", "missing column(s) t, u"),
    ],
)
def test_csv_errors_name_the_line(tmp_path, text, message):
    (tmp_path / "x.csv").write_text(text)
    with pytest.raises(hk.ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        read_signal(tmp_path / "x.csv", ("t", "u"))


def test_non_utf8_csv(tmp_path):
    (tmp_path / "x.csv").write_bytes(b"t,u\n0,1\xff\n1,2\n")
    with pytest.raises(hk.ParameterError, match="not a UTF-8"):
        read_signal(tmp_path / "x.csv", ("t", "u"))


@pytest.mark.parametrize(
    "value,message",
    [
        ("abc", "is a string"),
        (np.array([1, 2, 3]) + 1j, "is complex"),
        (np.ones((2, 3)), r"has shape \(2, 3\); expected a vector"),
        (np.array([[1.0], [2.0, 3.0]], dtype=object), "is a cell array"),
        ({"a": 1.0}, "is a struct"),
        (np.array([1.0, np.nan, 3.0]), r"non-finite values \(u\[1\] = nan\)"),
    ],
)
def test_mat_variable_types(tmp_path, value, message):
    from scipy.io import savemat

    savemat(tmp_path / "x.mat", {"t": np.arange(3.0), "u": value})
    with pytest.raises(hk.ParameterError, match=message):
        read_signal(tmp_path / "x.mat", ("t", "u"))


def test_mat_one_sample_and_lengths(tmp_path):
    from scipy.io import savemat

    savemat(tmp_path / "one.mat", {"t": np.array([0.0]), "u": np.array([1.0])})
    with pytest.raises(hk.ParameterError, match="at least 2 samples, got 1"):
        read_signal(tmp_path / "one.mat", ("t", "u"))
    savemat(tmp_path / "len.mat", {"t": np.arange(3.0), "u": np.arange(4.0)})
    with pytest.raises(hk.ParameterError, match="different lengths"):
        read_signal(tmp_path / "len.mat", ("t", "u"))
    write_mat(tmp_path / "ok.mat", t=np.arange(3.0), u=np.arange(3.0) * 2)
    assert read_signal(tmp_path / "ok.mat", ("t", "u"))["u"].tolist() == [0.0, 2.0, 4.0]


finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=30))
def test_format_rows_round_trips_every_double(values):
    text = format_rows(np.array(values, dtype=float).reshape(-1, 1))
    back = [float(s) for s in text.splitlines()]
    assert back == values
    assert all(np.signbit(a) == np.signbit(b) for a, b in zip(back, values, strict=True))


def test_format_rows_matches_repr_on_common_values():
    values = [0.0, -0.0, 1.0, 0.1, 0.3, 2.5, 100.0, 1e-4, 1e-5, 1e15, 1e16, 123456789012345678.0, -7.25e-7]
    text = format_rows(np.array(values).reshape(-1, 1)).splitlines()
    assert text == [repr(v) for v in values]
    assert format_rows(np.array([[1.5, 3.0, 1e-300]]), int_columns=(1,)) == "1.5,3,1e-300\n"


def test_atomic_target_removes_the_temporary_on_error(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_target(target) as tmp:
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_atomic_target_refuses_to_replace_without_overwrite(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")
    with pytest.raises(hk.ParameterError, match="already exists; pass --overwrite"):
        write_csv(target, ["a"], [[1.0, 2.0]], overwrite=False)
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_written_files_get_normal_permissions_and_no_empty_file(tmp_path):
    path = write_csv(tmp_path / "a.csv", ["a"], [[1.0]])
    mode = stat.S_IMODE(os.stat(path).st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask
    with pytest.raises(hk.ParameterError, match="0 bytes"), atomic_target(tmp_path / "e.png"):
        pass  # nothing written: e.g. a full disk made the writer give up silently
    assert not (tmp_path / "e.png").exists()


def test_response_to_csv_is_fast_path_and_exact(tmp_path):
    m = hk.Ferroelectric180.from_preset(grid=hk.GridParams(8, 8))
    t = np.linspace(0.0, 0.1, 21)
    resp = m.simulate(t, 1e6 * np.sin(30 * t))
    resp.to_csv(tmp_path / "r.csv")
    back = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(back[:, 2], resp.polarization)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]
