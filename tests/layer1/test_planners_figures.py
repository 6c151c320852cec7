"""Heading-sequence figures: the drawn course follows the straight legs; the PNGs are written."""

import numpy as np

from vastpath.layer1.objective import course_points
from vastpath.layer1.planners import plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingPlanner
from vastpath.viz.headings import course_polar, plot_heading_panels, plot_heading_sequence

PNG = b"\x89PNG\r\n\x1a\n"


def test_drawn_course_lies_on_the_straight_legs():
    m = ProbabilityMap.random(1)
    seq = plan_headings(m, HeadingPlanner(method="exact")).sequence
    line = course_polar(m, seq)
    xy = line[:, 1:2] * np.stack([np.cos(line[:, 0]), np.sin(line[:, 0])], axis=1)
    pts = course_points(m.start_km, m.centroid_km, seq[None])[0]
    a, b = pts[:-1], pts[1:]
    t = np.clip(np.einsum("nkd,kd->nk", xy[:, None] - a, b - a) / np.sum((b - a) ** 2, 1), 0, 1)
    dist = np.linalg.norm(xy[:, None] - (a + t[..., None] * (b - a)), axis=2).min(axis=1)
    assert dist.max() < 1e-9
    np.testing.assert_allclose(xy[0], m.start_km)
    np.testing.assert_allclose(xy[-1], [0, 0], atol=1e-9)
    assert np.all(np.abs(np.diff(line[:-1, 0])) < np.pi)  # unwrapped: no jump round the circle


def test_heading_figures_are_written(tmp_path):
    m = ProbabilityMap.random(2)
    seqs = {
        k: plan_headings(m, HeadingPlanner(method=k, iterations=5), 0).sequence
        for k in ("iaco", "dstar", "exact")
    }
    one = plot_heading_sequence(m, seqs["iaco"], tmp_path / "b.png")
    panels = plot_heading_panels(m, seqs, tmp_path / "p.png", "three methods")
    assert one.read_bytes()[:8] == PNG and panels.read_bytes()[:8] == PNG
