"""save_figure: matplotlib's pixels, written as RGB."""

import io

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from vastpath.viz.maps import save_figure


def _figure(projection: str | None) -> Figure:
    fig = Figure(figsize=(3, 2.5))
    ax = fig.add_subplot(projection=projection)
    t = np.linspace(0, 6, 50)
    if projection == "3d":
        ax.plot(t, np.sin(t), t, lw=2, label="route")
    else:
        ax.plot(t, np.sin(t) + 2, lw=2, label="route")
        ax.fill_between(t, 1, 2 + np.cos(t), alpha=0.3)
    ax.set_title("a title")
    ax.legend()
    return fig


@pytest.mark.parametrize("projection", [None, "polar", "3d"])
def test_the_png_has_the_pixels_of_savefig_as_rgb(projection, tmp_path):
    buffer = io.BytesIO()
    _figure(projection).savefig(buffer, format="png", dpi=90)
    path = save_figure(_figure(projection), tmp_path / "f.png", dpi=90)
    with Image.open(buffer) as ref, Image.open(path) as got:
        assert (ref.mode, got.mode) == ("RGBA", "RGB")
        assert got.info["dpi"] == pytest.approx((90, 90), abs=0.01)
        ref_px, got_px = np.asarray(ref), np.asarray(got)
    assert (ref_px[..., 3] == 255).all()  # opaque: nothing is lost with the alpha channel
    assert np.array_equal(got_px, ref_px[..., :3])
