"""A figure's PNG file holds exactly the pixels matplotlib draws: the toolkit's own encoder
(:func:`airfoil_tool.plots.figures.encode_png`) decodes, by an independent PNG reader (PIL), to
the array it was given, with its resolution, and a figure written by :func:`write_figure` has the
pixels of matplotlib's own PNG of it. Text at a size whose font was looked up beforehand
(:func:`warm_fonts`, done before the drawing processes fork) is drawn without a font search."""

from __future__ import annotations

import io

import numpy as np
import pytest

from airfoil_tool.plots.figures import encode_png


def _decode(data: bytes):
    from PIL import Image

    im = Image.open(io.BytesIO(data))
    im.load()
    return im


def test_golden_png_round_trip_gives_back_every_pixel_and_the_resolution():
    rng = np.random.default_rng(7)
    rgba = rng.integers(0, 256, (37, 53, 4), dtype=np.uint8)      # odd sizes, every byte value
    rgba[5:9, :, :] = (255, 255, 255, 255)                          # runs of one colour too
    data = encode_png(rgba, dpi=110, software="test")
    im = _decode(data)
    assert im.mode == "RGBA" and im.size == (53, 37)
    assert np.array_equal(np.asarray(im), rgba)
    assert im.info["dpi"] == pytest.approx((110, 110), abs=0.01)
    assert im.info["Software"] == "test"


def test_invariant_png_encoder_refuses_an_array_that_is_not_rgba():
    with pytest.raises(ValueError, match="height, width, 4"):
        encode_png(np.zeros((4, 4, 3), np.uint8), dpi=100)


@pytest.mark.slow
@pytest.mark.parametrize("dpi", [110, 150])
def test_invariant_written_png_has_the_pixels_of_matplotlibs_own_png(tmp_path, dpi):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from airfoil_tool.plots.figures import write_figure

    fig, ax = plt.subplots(figsize=(3.3, 2.15))                    # 3.3 x 110 = 363.00000000000006
    ax.plot([0, 1, 2], [0, 1, 0.5], label="a line")
    ax.fill_between([0, 1, 2], 0, [0.2, 0.4, 0.1], alpha=0.4, hatch="//")
    ax.set_title("Title [unit]")
    ax.legend()
    own = io.BytesIO()
    fig.savefig(own, format="png", dpi=dpi)
    write_figure(fig, tmp_path / "f.png", ".png", dpi)
    plt.close(fig)
    ours, theirs = _decode((tmp_path / "f.png").read_bytes()), _decode(own.getvalue())
    assert ours.size == theirs.size == (int(3.3 * dpi), int(2.15 * dpi))
    assert np.array_equal(np.asarray(ours), np.asarray(theirs))
    assert ours.info["dpi"] == pytest.approx(theirs.info["dpi"], abs=0.01)


def test_invariant_text_at_a_warmed_size_is_drawn_without_searching_the_fonts_again():
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.font_manager import FontManager

    from airfoil_tool.plots.figures import warm_fonts

    searches = FontManager._findfont_cached.cache_info         # matplotlib's cache of the search

    def draw(size):
        fig = Figure(figsize=(1, 1))
        FigureCanvasAgg(fig)
        fig.text(0.1, 0.1, "J* [-]", fontsize=size)
        before = searches().misses
        fig.canvas.draw()
        return searches().misses - before

    warm_fonts((6.25,))                                         # a size no other test draws
    assert draw(6.25) == 0
    assert draw(6.75) >= 1                                      # not warmed: searched
