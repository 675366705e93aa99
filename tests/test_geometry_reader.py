"""The .dat reader: Selig/Lednicer by content, odd-but-valid files, bad files, fuzzing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import DATA, REPO
from airfoil_tool.errors import AirfoilError, InputError
from airfoil_tool.geometry import naca4, parse_airfoil, read_airfoil, selig_text

FIX = REPO / "tests" / "fixtures" / "geometry"
SD7037 = DATA / "coordinates" / "sd7037.dat"


@pytest.fixture(scope="module")
def ref():
    return read_airfoil(SD7037)


def _lines(foil, fmt="{:.5f} {:.5f}"):
    return [fmt.format(x, y) for x, y in foil.coords]


# ---------------------------------------------------------------- odd but valid files

def test_golden_lednicer_and_selig_read_to_the_same_outline(ref):
    led = read_airfoil(FIX / "sd7037_lednicer.dat")
    assert led.name.startswith("SD7037-092-88")
    np.testing.assert_allclose(led.coords, ref.coords, atol=1e-12)


def test_robust_clockwise_percent_mixed_separators_latin1_name(ref):
    f = read_airfoil(FIX / "sd7037_clockwise_percent.dat")
    assert "°" in f.name                          # a Latin-1 byte in the name line
    np.testing.assert_allclose(f.coords, ref.coords, atol=6e-6)   # file has 3 decimals of %


def test_robust_duplicated_le_point_and_no_name_line(ref):
    f = read_airfoil(FIX / "sd7037_dup_le_noname.dat")
    assert f.name == "sd7037_dup_le_noname"       # file stem when there is no name line
    np.testing.assert_allclose(f.coords, ref.coords, atol=0)


def test_robust_name_with_digits_and_blank_trailing_lines(ref):
    text = "NACA 4412\n\n" + "\n".join(_lines(ref)) + "\n\n  \n\t\n"
    f = parse_airfoil(text)
    assert f.name == "NACA 4412"
    np.testing.assert_allclose(f.coords, ref.coords, atol=1e-12)


def test_robust_lednicer_without_count_line_and_starting_at_le(ref):
    xy = ref.coords
    ile = int(np.argmin(xy[:, 0]))
    up, lo = xy[: ile + 1][::-1], xy[ile:]
    text = "two blocks\n" + "\n".join(f"{x} {y}" for x, y in up) + "\n\n" + \
        "\n".join(f"{x} {y}" for x, y in lo) + "\n"
    np.testing.assert_allclose(parse_airfoil(text).coords, xy, atol=1e-12)
    # a closed loop that starts at the LE and runs over the lower surface first
    loop = np.concatenate([xy[ile:], xy[1: ile + 1]])   # LE -> lower -> TE -> upper -> LE
    f = parse_airfoil("loop\n" + "\n".join(f"{x} {y}" for x, y in loop))
    np.testing.assert_allclose(f.coords, xy, atol=1e-12)
    # the same with a blunt trailing edge (NACA 0012, open TE)
    b = naca4("0012", 61).coords
    ib = int(np.argmin(b[:, 0]))
    loop = np.concatenate([b[ib:], b[: ib + 1]])
    f = parse_airfoil("loop\n" + "\n".join(f"{float(x)!r} {float(y)!r}" for x, y in loop))
    np.testing.assert_allclose(f.coords, b, atol=1e-15)


def test_robust_fortran_exponents_and_semicolons():
    n = naca4("0012", 41)
    text = "exp\n" + "\n".join(f"{x:.8e};{y:.8e}".replace("e", "D") for x, y in n.coords)
    np.testing.assert_allclose(parse_airfoil(text).coords, n.coords, rtol=1e-8, atol=1e-12)


def test_invariant_selig_text_reads_back(ref):
    g = parse_airfoil(selig_text(ref))
    np.testing.assert_allclose(g.coords, ref.coords, atol=1e-7)
    # a numeric-looking name is protected so that it is not read back as a coordinate pair
    h = parse_airfoil(selig_text(ref.with_name("4412 12")))
    assert h.n_points == ref.n_points and "4412 12" in h.name


# ---------------------------------------------------------------- bad files

def _bad(tmp_path, name, content: bytes | str):
    p = tmp_path / name
    p.write_bytes(content.encode() if isinstance(content, str) else content)
    return p


def _body(ref, n=None):
    return "\n".join(_lines(ref)[: n or ref.n_points])


@pytest.mark.parametrize("case,make,line,words", [
    ("text", lambda b: "foil\n" + b.replace("0.50", "abc", 1) if "0.50" in b else "foil\n" + b + "\nabc def",
     True, "coordinate pair"),
    ("few", lambda b: "foil\n" + "\n".join(b.splitlines()[:6]), False, "at least 10"),
    ("nan", lambda b: "foil\n" + b.replace(b.splitlines()[5], "0.5 nan"), True, "NaN or inf"),
    ("inf", lambda b: "foil\n" + b.replace(b.splitlines()[7], "inf 0.1"), True, "NaN or inf"),
    ("three", lambda b: "foil\n" + b.replace(b.splitlines()[3], "0.9 0.01 0.2"), True, "found 3"),
    ("zero_chord", lambda b: "foil\n" + "\n".join(f"0.5 {0.01 * i}" for i in range(20)), False, "zero chord"),
    ("empty", lambda b: "just a name\n\n", False, "no coordinate"),
    ("count", lambda b: "foil\n40. 40.\n" + b, True, "Lednicer count"),
])
def test_robust_bad_file_names_file_and_line(tmp_path, ref, case, make, line, words):
    p = _bad(tmp_path, f"{case}.dat", make(_body(ref)))
    with pytest.raises(InputError) as ei:
        read_airfoil(p)
    msg = str(ei.value)
    assert "\n" not in msg and str(p) in msg and words in msg
    if line:
        assert ei.value.line is not None and f"{p}:{ei.value.line}:" in msg


def test_robust_self_intersecting_outline(tmp_path, ref):
    xy = ref.coords.copy()
    xy[[10, 50]] = xy[[50, 10]]                   # swap an upper and a lower point
    p = _bad(tmp_path, "cross.dat", "crossed\n" + "\n".join(f"{x} {y}" for x, y in xy))
    with pytest.raises(InputError, match="self-intersecting"):
        read_airfoil(p)


@pytest.mark.parametrize("content", [
    "SD7037\n1 0\n".encode("utf-16"),
    bytes(range(256)) * 4,
    b"\x00\x01\x02binary",
])
def test_robust_unreadable_encoding(tmp_path, content):
    with pytest.raises(InputError, match="not a text coordinate file|coordinate pair|no coordinate"):
        read_airfoil(_bad(tmp_path, "enc.dat", content))


def test_robust_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_airfoil(tmp_path / "nope.dat")
    with pytest.raises(InputError, match="is a folder, not a coordinate file"):
        read_airfoil(tmp_path)


# ---------------------------------------------------------------- property tests

_SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _read_or_toolkit_error(data: bytes) -> None:
    try:
        f = parse_airfoil(data, path="fuzz.dat")
    except AirfoilError as e:
        assert "\n" not in str(e)
        return
    assert f.n_points >= 10 and np.all(np.isfinite(f.coords))


@_SETTINGS
@given(st.binary(max_size=2000))
def test_robust_random_bytes_only_toolkit_errors(data):
    _read_or_toolkit_error(data)


_BASE = SD7037.read_bytes()
_TOKENS = [b" ", b"\t", b",", b";", b"\n", b"\r\n", b"nan", b"-", b".", b"e", b"1e999", b"0", b"1",
           b"99.", b"61. 61.", b"\xff\xfe", b"\x00", b"\xe9", b"abc", b"", b"100", b"-0.5 0.2\n"]


@st.composite
def _mutated(draw):
    data = bytearray(_BASE)
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["insert", "delete", "replace", "dupline", "dropline", "swap"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "insert":
            data[i:i] = draw(st.sampled_from(_TOKENS))
        elif op == "delete":
            del data[i: i + draw(st.integers(1, 30))]
        elif op == "replace":
            data[i: i + 1] = draw(st.sampled_from(_TOKENS))
        else:
            lines = bytes(data).split(b"\n")
            k = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if op == "dupline":
                lines.insert(k, lines[k])
            elif op == "dropline":
                lines = lines[:k] + lines[k + draw(st.integers(1, 40)):]
            else:
                lines[k], lines[j] = lines[j], lines[k]
            data = bytearray(b"\n".join(lines))
    return bytes(data)


@_SETTINGS
@given(_mutated())
def test_robust_mutated_files_only_toolkit_errors(data):
    _read_or_toolkit_error(data)


@_SETTINGS
@given(st.lists(st.tuples(st.floats(allow_nan=True, allow_infinity=True, width=32),
                          st.floats(allow_nan=True, allow_infinity=True, width=32)),
                min_size=0, max_size=60),
       st.sampled_from([" ", "\t", ",", ";", "  "]))
def test_robust_random_coordinate_lists_only_toolkit_errors(pts, sep):
    text = "random\n" + "\n".join(f"{x!r}{sep}{y!r}" for x, y in pts)
    _read_or_toolkit_error(text.encode())


def test_robust_a_fifo_or_a_device_is_refused_unread(tmp_path):
    import os

    fifo = tmp_path / "pipe.dat"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        read_airfoil(fifo)          # returns at once: the open never blocks
    with pytest.raises(InputError, match="device"):
        read_airfoil("/dev/zero")   # never read until memory runs out
