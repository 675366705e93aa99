"""The design report in a real browser (headless Chromium, 1400 px wide): every figure is there
and decodes, and the page is not blank. Skipped when Chromium is not installed.

Also checks the embedded images without a browser: each ``<img>`` of ``report.html`` is a PNG that
decodes to a non-empty picture, one per figure the design writes.
"""

from __future__ import annotations

import base64
import io
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from airfoil_tool import design as D
from airfoil_tool.designcfg import load_design

pytestmark = pytest.mark.browser

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)),
                None)

SMALL = """
[planform]
n_stations = 30
[simulate]
aero = ["paper", "bemt"]
duration_s = 0.5
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("browser")
    (d / "d.toml").write_text(SMALL)
    cfg = load_design(d / "d.toml")
    res, files = D.run_design(cfg, d / "out")
    return d / "out", files


def _images(html: str) -> list[bytes]:
    return [base64.b64decode(b) for b in re.findall(r"<img[^>]+src='data:image/png;base64,([^']+)'", html)]


def test_e2e_every_figure_is_embedded_and_decodes(report):
    from PIL import Image

    out, files = report
    html = (out / "report.html").read_text()
    pngs = [k for k, v in files.items() if Path(v).suffix == ".png"]
    imgs = _images(html)
    assert len(imgs) == len(pngs) == html.count("<img ")
    for data in imgs:
        im = Image.open(io.BytesIO(data))
        im.load()
        assert im.size[0] > 100 and im.size[1] > 100
        a = np.asarray(im.convert("L"), float)
        assert a.std() > 5.0                      # a picture, not a blank canvas


def _chromium(*args, timeout=120):
    return subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed")
def test_e2e_report_renders_in_chromium_with_no_broken_image(report, tmp_path):
    from PIL import Image

    out, _ = report
    html = (out / "report.html").read_text()
    # the browser's own verdict on every image: decoded, with a non-zero size once laid out
    probe = ("<script>window.addEventListener('load',function(){var bad=0,n=0;"
             "document.querySelectorAll('img').forEach(function(i){n++;"
             "if(!i.complete||i.naturalWidth===0||i.getBoundingClientRect().width===0)bad++;});"
             "document.body.setAttribute('data-images',n+' '+bad);});</script>")
    page = tmp_path / "probe.html"
    page.write_text(html.replace("</body>", probe + "</body>"))
    r = _chromium("--window-size=1400,5000", "--virtual-time-budget=10000", "--dump-dom", page.as_uri())
    m = re.search(r"data-images=\"(\d+) (\d+)\"", r.stdout)
    assert m, r.stderr[-2000:]
    assert int(m.group(1)) == html.count("<img ") > 0 and int(m.group(2)) == 0
    shot = tmp_path / "report.png"
    _chromium(f"--screenshot={shot}", "--window-size=1400,5000", (out / "report.html").as_uri())
    im = np.asarray(Image.open(shot).convert("L"), float)
    assert im.shape == (5000, 1400)
    assert im.std() > 20.0 and (im < 128).mean() > 0.01       # text and figures, not a blank page
