"""The maps of the heading benchmark: ``len(MAPS)`` seeded maps of the paper's scale (radius
700 km, Sec. 4.3.1) or larger, 13-20 rings of Eq. 11 moves, each allowing at least
``MIN_SEQUENCES`` heading sequences (counted exactly by :func:`count_sequences`), with four
patterns of blocked sub-regions:

- ``scatter``: sub-regions blocked independently, P uniform (as ``ProbabilityMap.random``);
- ``walls``: arcs of a ring blocked across the start-target line and radial spokes, so the
  course must go round their ends;
- ``fog``: elliptical fog banks blocked, P lowered in a halo around them (Sec. 3.2's
  visibility grades);
- ``mixed``: walls, fog banks and a light scatter.

Outside ``scatter``, P is a smooth random field (Gaussian bumps) plus noise in [0.2, 0.8].
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from vastpath.experiments.paper_values import MAP_RADIUS_KM
from vastpath.layer1.graph import successor_table
from vastpath.layer1.probmap import ProbabilityMap

MIN_SEQUENCES = 100_000
"""Every benchmark map allows at least this many heading sequences."""
KINDS = ("scatter", "walls", "fog", "mixed")
MAX_REDRAWS = 200


@dataclass(frozen=True)
class BenchMap:
    """How one benchmark map is drawn: its pattern ``kind``, ``seed`` and size."""

    id: str
    kind: str
    seed: int
    radius_km: float
    rings: int
    outer_sectors: int


def _bench_maps(count: int = 24) -> tuple[BenchMap, ...]:
    """``count`` maps cycling through the kinds, radius 700 / 1050 / 1400 km, 13-20 rings."""
    maps = []
    for i in range(count):
        radius = MAP_RADIUS_KM * (1.0 + 0.5 * ((i // len(KINDS)) % 3))
        maps.append(
            BenchMap(
                id=f"h{i:02d}",
                kind=KINDS[i % len(KINDS)],
                seed=1000 + i,
                radius_km=radius,
                rings=13 + (i * 3) % 8,
                outer_sectors=32 if radius <= MAP_RADIUS_KM else 64,
            )
        )
    return tuple(maps)


MAPS: tuple[BenchMap, ...] = _bench_maps()
MAP_BY_ID = {m.id: m for m in MAPS}


def count_sequences(prob_map: ProbabilityMap) -> int:
    """Exact number of allowed heading sequences from the start (Eq. 11 moves, no blocked
    sub-region): ``n(k) = sum of n(successors)``, ring by ring outward, ``n = 1`` on an
    unblocked innermost sub-region. Python integers, so no count overflows."""
    succ = successor_table(prob_map.sectors)
    count = np.where(~prob_map.blocked & (prob_map.ring_of == 0), 1, 0).astype(object)
    for r in range(1, prob_map.start_ring + 1):
        ring = np.arange(prob_map.offsets[r], prob_map.offsets[r + 1])
        cand = succ[ring]
        vals = np.where(cand >= 0, count[np.maximum(cand, 0)], 0).sum(axis=1)
        count[ring] = np.where(prob_map.blocked[ring], 0, vals)
    return int(count[prob_map.start_subregion])


def ring_layout(spec: BenchMap, gen: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Ring edges (widths jittered by +-25 % around R / rings) and sector counts: 8, 16, then
    32, and ``outer_sectors`` from 700 km out (each count keeps or doubles outward, Eq. 11)."""
    widths = gen.uniform(0.75, 1.25, spec.rings)
    edges = np.concatenate([[0.0], np.cumsum(widths / widths.sum() * spec.radius_km)])
    sectors = np.full(spec.rings, 32, dtype=np.int64)
    sectors[0], sectors[1] = 8, 16
    sectors[(edges[:-1] >= MAP_RADIUS_KM) & (np.arange(spec.rings) > 2)] = spec.outer_sectors
    return edges, sectors


def smooth_field(points: np.ndarray, radius_km: float, gen: np.random.Generator) -> np.ndarray:
    """A smooth random field in [0, 1] at ``points`` (six Gaussian bumps, min-max scaled)."""
    centres = _disc_points(6, radius_km, gen)
    widths = gen.uniform(0.15, 0.4, 6) * radius_km
    amps = gen.uniform(-1.0, 1.0, 6)
    d2 = np.sum((points[:, None, :] - centres[None]) ** 2, axis=-1)
    field = np.sum(amps * np.exp(-d2 / (2 * widths**2)), axis=1)
    span = np.ptp(field)
    return (field - field.min()) / span if span > 0 else np.full(len(points), 0.5)


def _disc_points(n: int, radius_km: float, gen: np.random.Generator) -> np.ndarray:
    r = radius_km * np.sqrt(gen.random(n))
    phi = gen.uniform(0.0, 2 * np.pi, n)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def _angle_gap(a: np.ndarray, b: float) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * (a - b))))


def walls(pm: ProbabilityMap, arcs: int, spokes: int, gen: np.random.Generator) -> np.ndarray:
    """Blocked mask of ``arcs`` ring arcs across the start-target line (30-80 degrees each
    side of a centre near the start's bearing) and ``spokes`` radial walls of 3-6 rings."""
    phi_start = float(np.arctan2(pm.start_km[1], pm.start_km[0]))
    b = pm.bounds
    mid = 0.5 * (b[:, 2] + b[:, 3])
    ring = pm.ring_of
    blocked = np.zeros(pm.n_subregions, dtype=bool)
    for _ in range(arcs):
        r = int(gen.integers(2, pm.start_ring - 1))
        centre = phi_start + gen.normal(0.0, 0.4)
        half = np.radians(gen.uniform(30.0, 80.0))
        blocked |= (ring == r) & (_angle_gap(mid, centre) <= half)
    for _ in range(spokes):
        angle = phi_start + gen.normal(0.0, 0.8)
        r0 = int(gen.integers(1, pm.start_ring - 2))
        r1 = min(r0 + int(gen.integers(3, 7)), pm.start_ring - 1)
        inside = (b[:, 2] <= np.mod(angle, 2 * np.pi)) & (np.mod(angle, 2 * np.pi) < b[:, 3])
        blocked |= inside & (ring >= r0) & (ring <= r1)
    return blocked


def fog_banks(
    pm: ProbabilityMap, banks: int, gen: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Blocked mask of ``banks`` elliptical fog banks near the start-target line, and a P
    factor in (0.4, 1] that lowers P in a halo around them."""
    phi_start = float(np.arctan2(pm.start_km[1], pm.start_km[0]))
    radius = float(pm.edges_km[-1])
    c = pm.centroid_km
    blocked = np.zeros(pm.n_subregions, dtype=bool)
    factor = np.ones(pm.n_subregions)
    for _ in range(banks):
        rho = gen.uniform(0.2, 0.85) * radius
        phi = phi_start + gen.normal(0.0, 0.6)
        centre = rho * np.array([np.cos(phi), np.sin(phi)])
        a, b = gen.uniform(0.08, 0.25) * radius, gen.uniform(0.04, 0.12) * radius
        turn = gen.uniform(0.0, np.pi)
        rot = np.array([[np.cos(turn), np.sin(turn)], [-np.sin(turn), np.cos(turn)]])
        u = (c - centre) @ rot.T
        scaled = np.hypot(u[:, 0] / a, u[:, 1] / b)
        blocked |= scaled <= 1.0
        factor *= 1.0 - 0.6 * np.exp(-np.maximum(scaled - 1.0, 0.0) / 0.5)
    return blocked, factor


def draw_pattern(
    spec: BenchMap, pm: ProbabilityMap, gen: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Blocked mask and P of one draw of ``spec.kind`` on the geometry of ``pm``."""
    n = pm.n_subregions
    noise = gen.uniform(0.0, 1.0, n)
    if spec.kind == "scatter":
        return gen.random(n) < 0.12, 0.2 + 0.6 * noise
    P = 0.2 + 0.6 * (0.5 * smooth_field(pm.centroid_km, spec.radius_km, gen) + 0.5 * noise)
    blocked = np.zeros(n, dtype=bool)
    if spec.kind in ("walls", "mixed"):
        two = spec.kind == "walls"
        blocked |= walls(pm, int(gen.integers(2, 4)) if two else 1, 2 if two else 1, gen)
    if spec.kind in ("fog", "mixed"):
        fog, factor = fog_banks(pm, int(gen.integers(2, 5)) if spec.kind == "fog" else 2, gen)
        blocked |= fog
        P = 0.2 + (P - 0.2) * factor
    if spec.kind == "mixed":
        blocked |= gen.random(n) < 0.05
    return blocked, P


@functools.cache
def bench_map(map_id: str) -> ProbabilityMap:
    """Benchmark map ``map_id``: its ring layout, then patterns redrawn from the same seeded
    stream until the start reaches the target through at least ``MIN_SEQUENCES`` sequences."""
    spec = MAP_BY_ID[map_id]
    gen = np.random.default_rng(spec.seed)
    edges, sectors = ring_layout(spec, gen)
    phi = gen.uniform(0.0, 2 * np.pi)
    start = 0.999 * spec.radius_km * np.array([np.cos(phi), np.sin(phi)])
    n = int(sectors.sum())
    free = ProbabilityMap(edges, sectors, np.full(n, 0.5), np.zeros(n, bool), start)
    for _ in range(MAX_REDRAWS):
        blocked, P = draw_pattern(spec, free, gen)
        blocked[free.start_subregion] = False
        P = np.where(blocked, 0.0, P)
        pm = ProbabilityMap(edges, sectors, P, blocked, start)
        if count_sequences(pm) >= MIN_SEQUENCES:
            return pm
    raise RuntimeError(f"map {map_id}: no draw with {MIN_SEQUENCES} sequences")
