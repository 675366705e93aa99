"""Robustness: the bad-input corpus (tests/bad_inputs/cases.toml) through the CLI.

Each case must exit with status 2 (or the case's ``exit``: 3 when the machine, not the input, is
at fault), print exactly one line on stderr that names the problem (the case's ``expect`` text: a
file, an option or a key), print no traceback, leave no new file in the working folder, and leave
the pre-existing file there unchanged.

Every case runs in-process (``airfoil_tool.cli.main``, the console script's entry point); the
cases marked ``e2e = true`` also run through the real CLI in a subprocess in the default tier,
and in the ``slow`` tier (``pytest --all``) so does the first case of every command and exit
status, so that each command's error path is seen once from a real process start.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from conftest import DATA, run_cli
from inproc import invoke

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

BAD = Path(__file__).resolve().parent / "bad_inputs"
CASES = tomllib.loads((BAD / "cases.toml").read_text())["case"]
IDS = [c["name"] for c in CASES]


def _expand(a: str) -> str:
    return a.replace("{bad}", str(BAD)).replace("{coord}", str(DATA / "coordinates"))


def _folder(root: Path) -> Path:
    shutil.copy(BAD / "existing.txt", root / "existing.txt")
    return root


def _check(case, r, d: Path) -> None:
    before = (BAD / "existing.txt").read_bytes()
    err_lines = [ln for ln in r.stderr.splitlines() if ln.strip() and "warning:" not in ln]
    assert r.returncode == case.get("exit", 2), (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr
    assert len(err_lines) == 1, r.stderr
    assert case["expect"] in err_lines[0], err_lines[0]
    assert err_lines[0].split(":")[0].startswith("airfoil"), err_lines[0]
    left = sorted(p.name for p in d.iterdir())
    assert left == ["existing.txt"], left
    assert (d / "existing.txt").read_bytes() == before


def test_invariant_corpus_is_large_and_names_unique():
    assert len(IDS) >= 40 and len(set(IDS)) == len(IDS)
    assert 4 <= sum(bool(c.get("e2e")) for c in CASES) <= 8   # the real-CLI subset stays small


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_robust_bad_input_is_one_line_exit_2_or_3(case, tmp_path):
    d = _folder(tmp_path)
    _check(case, invoke(*[_expand(a) for a in case["args"]], cwd=d), d)


@pytest.fixture(scope="module")
def real_runs(request, tmp_path_factory):
    """Run the selected cases of the real-CLI test once, four processes at a time."""
    from concurrent.futures import ThreadPoolExecutor

    wanted = [item.callspec.params["case"] for item in request.session.items
              if getattr(item, "originalname", "") == "test_e2e_bad_input_through_the_real_cli"]
    dirs = {c["name"]: _folder(tmp_path_factory.mktemp("case")) for c in wanted}  # mktemp is not thread-safe

    def one(case):
        d = dirs[case["name"]]
        return case["name"], (run_cli(*[_expand(a) for a in case["args"]], cwd=d, timeout=180), d)

    with ThreadPoolExecutor(max_workers=4) as ex:
        return dict(ex.map(one, wanted))


def _real_cli_cases() -> list:
    """The ``e2e`` cases, then (``slow``) the first case of each command and exit status."""
    seen: set = set()
    out = []
    for c in CASES:
        key = (c["args"][0] if c["args"] else "", c.get("exit", 2))
        if c.get("e2e"):
            out.append(pytest.param(c, id=c["name"]))
        elif key not in seen:
            out.append(pytest.param(c, id=c["name"], marks=pytest.mark.slow))
        seen.add(key)
    return out


def test_invariant_the_real_cli_sample_reaches_every_command():
    commands = {c["args"][0] for c in CASES if c["args"]}
    sampled = {p.values[0]["args"][0] for p in _real_cli_cases() if p.values[0]["args"]}
    assert sampled == commands and len(commands) >= 12


@pytest.mark.parametrize("case", _real_cli_cases())
def test_e2e_bad_input_through_the_real_cli(case, real_runs):
    r, d = real_runs[case["name"]]
    _check(case, r, d)
