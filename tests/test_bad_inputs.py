"""Robustness: the bad-input corpus (tests/bad_inputs/cases.toml) through the real CLI.

Each case must exit with status 2, print exactly one line on stderr that names the problem (the
case's ``expect`` text: a file, an option or a key), print no traceback, leave no new file in the
working folder, and leave the pre-existing file there unchanged.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from conftest import DATA, run_cli

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

BAD = Path(__file__).resolve().parent / "bad_inputs"
CASES = tomllib.loads((BAD / "cases.toml").read_text())["case"]


def _expand(a: str) -> str:
    return a.replace("{bad}", str(BAD)).replace("{coord}", str(DATA / "coordinates"))


def test_invariant_corpus_is_large_and_names_unique():
    names = [c["name"] for c in CASES]
    assert len(names) >= 40 and len(set(names)) == len(names)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Run every case once, four at a time (each is a separate process), keyed by name."""
    from concurrent.futures import ThreadPoolExecutor

    dirs = {c["name"]: tmp_path_factory.mktemp("case") for c in CASES}  # mktemp is not thread-safe

    def one(case):
        d = dirs[case["name"]]
        shutil.copy(BAD / "existing.txt", d / "existing.txt")
        r = run_cli(*[_expand(a) for a in case["args"]], cwd=d, timeout=180)
        return case["name"], (r, d)

    with ThreadPoolExecutor(max_workers=4) as ex:
        return dict(ex.map(one, CASES))


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_robust_bad_input_is_one_line_exit_2(case, results):
    r, d = results[case["name"]]
    before = (BAD / "existing.txt").read_bytes()
    err_lines = [ln for ln in r.stderr.splitlines() if ln.strip() and "warning:" not in ln]
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr
    assert len(err_lines) == 1, r.stderr
    assert case["expect"] in err_lines[0], err_lines[0]
    left = sorted(p.name for p in d.iterdir())
    assert left == ["existing.txt"], left
    assert (d / "existing.txt").read_bytes() == before
