"""Seeded synthetic terrain, visibility and wind grids: a correlated background plus features.

A :class:`~vastpath.scenario.SyntheticField` becomes a grid in four steps, all whole-array:

1. background: a Gaussian random field (white noise filtered in Fourier space) with the
   covariance ``exp(-r^2 / (2 correlation_km^2))``; terrain adds ridged noise at three finer
   scales. The noise is attached to a lattice anchored at the target, so the field at a place
   is the same whatever the grid's resolution or extent. The background is standardised to
   exactly ``mean`` and ``std`` over the grid;
2. the background is kept on the free side of the obstacle threshold: values past a knee
   two thirds of the way from ``mean`` to the threshold are compressed smoothly (tanh) so
   they approach the threshold but never reach it. Only planted features make obstacles;
3. each :class:`~vastpath.scenario.Feature` is planted, in the order listed
   (:func:`plant_features`): a wall (a value past the threshold) makes exactly its core
   (``width_km / 2`` around its arc) obstacle, rising from the threshold at the core's edge
   to ``value`` on the arc, with foothills that stay free; any other feature blends to
   ``value`` on its core and fades out over a further ``width_km``;
4. the result is clipped to ``[min, max]`` and to the factor's physical floor (visibility and
   wind speed are never negative).

The same spec on the same grid gives the same field bit for bit; on another grid, the same
landscape (up to the interpolation and the grid's own standardisation).
"""

from __future__ import annotations

import numpy as np
from scipy import fft, sparse

from vastpath.env.factors import FACTORS, Factor
from vastpath.errors import InputError
from vastpath.scenario import Feature, SyntheticField

KNEE_FRACTION = 2.0 / 3.0
"""Where background compression starts, as a fraction of the way from mean to threshold."""

THRESHOLD_MARGIN = 1e-5
"""Relative gap kept between the background and the threshold (survives float32 rounding)."""

RIDGE_OCTAVES = (0.5, 0.25, 0.125)
"""Terrain ridge scales as fractions of ``correlation_km``; octave ``k`` has weight ``2^-k``."""

LATTICE_PER_CORRELATION = 6
"""Noise lattice points per correlation length (the field is band-limited far below that)."""

KERNEL_REACH = 4.0
"""Lattice margin beyond the grid, in kernel stds: the kernel's weight beyond is < 1e-7."""

STREAMS_PER_FACTOR = 16
"""Noise streams reserved per factor, so equal seeds still give independent factors."""

RIDGE_WEIGHT = 1.0
"""Largest weight of the (unit-std) ridged noise against the unit-std large-scale terrain."""


_SPLITMIX = np.array([0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB], np.uint64)


def _mix(z: np.ndarray) -> np.ndarray:
    """SplitMix64 finaliser: a bijective 64-bit hash (uint64 arrays wrap modulo 2^64)."""
    z = z + _SPLITMIX[0]
    z = (z ^ (z >> np.uint64(30))) * _SPLITMIX[1]
    z = (z ^ (z >> np.uint64(27))) * _SPLITMIX[2]
    return z ^ (z >> np.uint64(31))


NOISE_BLOCK = 1 << 17
"""Lattice points per block of :func:`lattice_noise`: its temporaries (about six arrays of
the block) stay at a few MiB whatever the lattice."""


def lattice_noise(seed: int, stream: int, iy: np.ndarray, ix: np.ndarray) -> np.ndarray:
    """Standard normal white noise on lattice points ``(iy[:, None], ix[None, :])``, a pure
    function of ``(seed, stream, iy, ix)``: counter-based (SplitMix64 hash of the indices,
    Box-Muller), so a point's value does not depend on which part of the lattice is drawn.
    Drawn in blocks of rows (:data:`NOISE_BLOCK` points)."""
    key = _mix(np.array([seed % 2**64], np.uint64) ^ _mix(np.array([stream], np.uint64)))
    cols = ix.astype(np.uint64)[None, :]
    out = np.empty((len(iy), len(ix)))
    step = max(1, NOISE_BLOCK // max(1, len(ix)))
    for a in range(0, len(iy), step):
        h = _mix(_mix(key ^ iy[a : a + step].astype(np.uint64)[:, None]) ^ cols)
        u1 = ((h >> np.uint64(11)).astype(np.float64) + 0.5) / 2.0**53
        u2 = (_mix(h) >> np.uint64(11)).astype(np.float64) / 2.0**53
        out[a : a + step] = np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)
    return out


def _gaussian_transfer(n: int, spacing_km: float, correlation_km: float, half: bool) -> np.ndarray:
    """1-D factor ``exp(-pi^2 l^2 f^2)`` of the separable transfer function (f in cycles/km)
    on the FFT frequencies of ``n`` points (the non-negative half for a real FFT axis)."""
    f = (fft.rfftfreq if half else fft.fftfreq)(n, d=spacing_km)
    return np.exp(-((np.pi * correlation_km * f) ** 2))


def _lattice_span(coord_km: np.ndarray, spacing_km: float, reach_km: float) -> tuple[int, int]:
    """First lattice index and FFT-friendly point count covering ``coord_km +- reach_km``."""
    first = int(np.floor((coord_km.min() - reach_km) / spacing_km))
    last = int(np.ceil((coord_km.max() + reach_km) / spacing_km))
    return first, fft.next_fast_len(last - first + 1, real=True)


def _cubic_weights(coord_km: np.ndarray, first: int, spacing_km: float, n: int) -> sparse.csr_array:
    """Sparse (len(coord), n) Catmull-Rom weights from lattice points ``(first + k) spacing``
    (k = 0 .. n-1) to the positions ``coord_km``: cubic, interpolating, C1."""
    u = coord_km / spacing_km - first
    i = np.floor(u).astype(np.int64)
    taps = np.arange(-1, 3)
    d = np.abs((u - i)[:, None] - taps)  # distance to the four nearest lattice points
    w = np.where(d <= 1, (1.5 * d - 2.5) * d * d + 1, ((-0.5 * d + 2.5) * d - 4) * d + 2)
    rows = np.repeat(np.arange(len(coord_km)), 4)
    return sparse.csr_array((w.ravel(), (rows, (i[:, None] + taps).ravel())), shape=(len(u), n))


def gaussian_random_field(
    x_km: np.ndarray, y_km: np.ndarray, correlation_km: float, seed: int, stream: int = 0
) -> np.ndarray:
    """Zero-mean, unit-variance stationary field with covariance ``exp(-r^2 / (2 l^2))`` at
    the grid ``(y_km[:, None], x_km[None, :])``, float32, the same at a point whatever grid.

    Counter-based white noise (:func:`lattice_noise`) on a lattice anchored at the origin
    with spacing ``l / LATTICE_PER_CORRELATION`` is low-pass filtered by the Gaussian transfer
    function ``H(f) = exp(-pi^2 l^2 |f|^2)`` (f in cycles/km), i.e. convolved with a Gaussian
    kernel of std ``l / sqrt(2)``, and divided by the exact output std ``sqrt(mean |H|^2)``
    (Parseval). The lattice reaches :data:`KERNEL_REACH` kernel stds beyond the grid on every
    side, so the FFT's wrap-around adds nothing and a point's value depends only on the noise
    around it: the field does not change with the grid's resolution or extent. H is below
    1e-30 at the lattice's Nyquist frequency, so the Catmull-Rom interpolation onto the grid
    is the last step.
    """
    spacing = correlation_km / LATTICE_PER_CORRELATION
    reach = KERNEL_REACH * correlation_km / np.sqrt(2.0) + 2.0 * spacing
    (fy0, ny), (fx0, nx) = (_lattice_span(c, spacing, reach) for c in (y_km, x_km))
    noise = lattice_noise(seed, stream, np.arange(fy0, fy0 + ny), np.arange(fx0, fx0 + nx))
    hy = _gaussian_transfer(ny, spacing, correlation_km, half=False)
    hx_full = _gaussian_transfer(nx, spacing, correlation_km, half=False)
    hx = _gaussian_transfer(nx, spacing, correlation_km, half=True)
    spectrum = fft.rfft2(noise, workers=-1)
    del noise  # one lattice less while the inverse transform runs
    spectrum *= (hy / np.sqrt(np.mean(hy**2) * np.mean(hx_full**2)))[:, None]
    spectrum *= hx[None, :]
    lattice = fft.irfft2(spectrum, s=(ny, nx), workers=-1, overwrite_x=True)
    wy = _cubic_weights(y_km, fy0, spacing, ny)
    wx = _cubic_weights(x_km, fx0, spacing, nx)
    return np.asarray((wx @ (wy @ lattice).T).T, dtype=np.float32)


def standardise(a: np.ndarray) -> np.ndarray:
    """``a`` shifted and scaled in place to zero mean and unit std over its cells."""
    a -= a.mean()
    std = a.std()
    if std > 0:
        a /= std
    return a


def ridged_terrain(
    x_km: np.ndarray, y_km: np.ndarray, correlation_km: float, seed: int, stream: int = 0
) -> np.ndarray:
    """Terrain texture: a smooth large-scale field plus ridged noise that is strong where the
    large-scale field is high (rugged mountains) and weak where it is low (smooth plains).

    Ridged noise ``(1 - |g|)^2`` of a unit Gaussian field g has sharp crests along the zero
    lines of g, like mountain chains; octaves at :data:`RIDGE_OCTAVES` of the correlation
    length (independent noise streams) are summed with halving weights, standardised, and
    added with the weight ``RIDGE_WEIGHT (1 + tanh(base)) / 2``. Neither mean nor std is
    fixed here.
    """
    base = gaussian_random_field(x_km, y_km, correlation_km, seed, stream)
    ridges = np.zeros_like(base)
    for k, fraction in enumerate(RIDGE_OCTAVES):
        g = gaussian_random_field(x_km, y_km, fraction * correlation_km, seed, stream + k + 1)
        np.abs(g, out=g)
        np.subtract(1.0, g, out=g)
        np.square(g, out=g)
        g *= np.float32(0.5**k)
        ridges += g
    ridges = standardise(ridges)
    ridges *= np.float32(0.5 * RIDGE_WEIGHT) * (1.0 + np.tanh(base))
    base += ridges
    return base


def soft_limit(values: np.ndarray, knee: float, limit: float) -> np.ndarray:
    """Compress values past ``knee`` (towards ``limit``) so they approach ``limit`` but never
    cross it: ``knee + (limit - knee) tanh(u)`` with ``u`` the overshoot in units of
    ``limit - knee``. Identity on the other side of the knee, continuous slope at the knee,
    increasing; float32 rounding onto the far side of ``limit`` is clamped. In place."""
    span = np.float32(limit - knee)
    past = values > knee if span > 0 else values < knee
    u = (values[past] - np.float32(knee)) / span
    capped = np.float32(knee) + span * np.tanh(u)
    values[past] = (np.minimum if span > 0 else np.maximum)(capped, np.float32(limit))
    return values


def arc_distance_km(x_km: np.ndarray, y_km: np.ndarray, feature: Feature) -> np.ndarray:
    """Distance (km) from points to the feature's centre curve: the arc of radius
    ``range_km`` spanning bearings ``bearing_deg +- arc_deg / 2`` (clockwise from north).

    Within the arc's span the nearest point is the radial projection; outside it, the nearer
    end of the arc. ``x_km`` and ``y_km`` broadcast against each other.
    """
    rho = np.hypot(x_km, y_km)
    bearing = np.degrees(np.arctan2(x_km, y_km))
    offset = (bearing - feature.bearing_deg + 180.0) % 360.0 - 180.0
    half = 0.5 * feature.arc_deg
    past_end = np.radians(np.maximum(np.abs(offset) - half, 0.0))
    r = feature.range_km
    return np.sqrt(np.maximum(rho**2 + r**2 - 2.0 * rho * r * np.cos(past_end), 0.0))


def feature_weight(distance_km: np.ndarray, width_km: float) -> np.ndarray:
    """Blend weight of a feature: 1 within ``width_km / 2`` of its centre curve (the core),
    then a smoothstep down to 0 at ``1.5 width_km`` (the footprint's edge)."""
    s = np.clip((distance_km - 0.5 * width_km) / width_km, 0.0, 1.0)
    return 1.0 - s * s * (3.0 - 2.0 * s)


def _footprint_window(feature: Feature, x_km: np.ndarray, y_km: np.ndarray) -> tuple[slice, slice]:
    """Row and column slices of the grid that hold the feature's footprint (with margin)."""
    half = 0.5 * feature.arc_deg
    ends = feature.bearing_deg + np.array([-half, half])
    cardinal = np.arange(0.0, 360.0, 90.0)
    inside = ((cardinal - feature.bearing_deg + 180.0) % 360.0 - 180.0) ** 2 <= half**2
    b = np.radians(np.concatenate([ends, cardinal[inside]]))
    reach = 1.5 * feature.width_km
    px, py = feature.range_km * np.sin(b), feature.range_km * np.cos(b)
    cols = np.searchsorted(x_km, [px.min() - reach, px.max() + reach])
    rows = np.searchsorted(y_km, [py.min() - reach, py.max() + reach])
    return slice(rows[0], rows[1]), slice(cols[0], cols[1])


def plant_features(
    field: np.ndarray,
    features: list[Feature],
    x_km: np.ndarray,
    y_km: np.ndarray,
    factor: Factor,
    threshold: float,
) -> np.ndarray:
    """Plant each feature into ``field`` in order (in place).

    A feature whose value breaks the threshold is a wall: on its core (``d <= width / 2``
    from the centre curve) the field runs from just past the threshold at the core's edge to
    ``value`` on the centre line (``1 - (2 d / width)^2``), so exactly the core cells are
    obstacles; around it the field rises (weight :func:`feature_weight`) to just short of
    the threshold at the core's edge. A wall is combined with the field by max (min for
    visibility), so it only adds obstacle: walls form a union of their cores. Any other
    feature blends as ``f <- (1 - w) f + w value`` (the later feature wins).
    """
    wall, free = _wall_limit(factor, threshold), _free_limit(factor, threshold)
    for feature in features:
        rows, cols = _footprint_window(feature, x_km, y_km)
        d = arc_distance_km(x_km[None, cols], y_km[rows, None], feature)
        w = feature_weight(d, feature.width_km).astype(np.float32)
        window = field[rows, cols]
        value = np.float32(feature.value)
        if factor.breaks(np.float64(feature.value), threshold):
            t = np.minimum(d / (0.5 * feature.width_km), 1.0).astype(np.float32)
            crest = np.float32(wall) + (value - np.float32(wall)) * (1.0 - t * t)
            foot = (1.0 - w) * window + w * np.float32(free)
            wall_field = np.where(d <= 0.5 * feature.width_km, crest, foot)
            # a wall only adds obstacle: it never lowers an earlier wall's core
            (np.maximum if factor.obstacle_above else np.minimum)(window, wall_field, out=window)
        else:
            window[...] = (1.0 - w) * window + w * value
    return field


def synthetic_field(
    spec: SyntheticField,
    factor: Factor,
    threshold: float,
    x_km: np.ndarray,
    y_km: np.ndarray,
) -> np.ndarray:
    """The grid (len(y), len(x)) float32 of a synthetic ``factor`` on cell centres
    ``x_km, y_km`` (regular, ascending), by the four steps of the module docstring.

    ``threshold`` is the factor's obstacle threshold; the background stays on its free side,
    so only the features make obstacle cells. Terrain (elevation) gets the ridged background.
    The result is clipped to ``[min, max]`` and to the factor's physical floor.
    """
    name = f"environment.{factor.name}"
    _check_spec(spec, factor, threshold, name)
    for key in ("direction_deg", "direction_std_deg"):
        if factor.name != "wind" and getattr(spec, key) is not None:
            raise InputError(f"{name}.{key}", "a direction is for the wind only")
    make = ridged_terrain if factor.name == "elevation" else gaussian_random_field
    stream = STREAMS_PER_FACTOR * list(FACTORS).index(factor.name)
    field = standardise(make(x_km, y_km, spec.correlation_km, spec.seed, stream))
    field *= np.float32(spec.std)
    field += np.float32(spec.mean)
    limit = _free_limit(factor, threshold)
    field = soft_limit(field, spec.mean + KNEE_FRACTION * (limit - spec.mean), limit)
    field = plant_features(field, spec.features, x_km, y_km, factor, threshold)
    return np.clip(field, *_bounds(spec, factor), out=field)


WIND_FROM_DEG = 270.0
"""Default mean direction a synthetic wind blows from (deg clockwise from north: westerly)."""

WIND_DIRECTION_STD_DEG = 30.0
"""Default std of a synthetic wind's direction about its mean (deg)."""

DIRECTION_STREAM = STREAMS_PER_FACTOR - 1
"""Noise stream of the wind's direction, after the wind speed's own (offset in its block)."""


def wind_direction_deg(spec: SyntheticField, x_km: np.ndarray, y_km: np.ndarray) -> np.ndarray:
    """Where a synthetic wind blows from (deg clockwise from north) on the grid
    ``(len(y), len(x))``: ``direction_deg`` plus ``direction_std_deg`` times a unit Gaussian
    random field of the speed's ``correlation_km`` and seed on its own noise stream, so the
    direction turns smoothly over the airspace and the speed grid is untouched."""
    mean = WIND_FROM_DEG if spec.direction_deg is None else spec.direction_deg
    std = WIND_DIRECTION_STD_DEG if spec.direction_std_deg is None else spec.direction_std_deg
    stream = STREAMS_PER_FACTOR * list(FACTORS).index("wind") + DIRECTION_STREAM
    g = standardise(gaussian_random_field(x_km, y_km, spec.correlation_km, spec.seed, stream))
    return mean + std * g.astype(float)


def _bounds(spec: SyntheticField, factor: Factor) -> tuple[float, float]:
    """The clip range: ``[min, max]`` of the spec within the factor's physical floor."""
    lo = max(v for v in (spec.min, factor.floor, -np.inf) if v is not None)
    return lo, np.inf if spec.max is None else spec.max


def _free_limit(factor: Factor, threshold: float) -> float:
    """The bound the background approaches: the threshold moved by a hair to the free side."""
    margin = THRESHOLD_MARGIN * max(abs(threshold), 1.0)
    return threshold - margin if factor.obstacle_above else threshold + margin


def _wall_limit(factor: Factor, threshold: float) -> float:
    """The threshold moved by a hair to the obstacle side: a wall's value at its core's edge."""
    return 2.0 * threshold - _free_limit(factor, threshold)


def _check_spec(spec: SyntheticField, factor: Factor, threshold: float, name: str) -> None:
    """The background must lie on the free side of the obstacle threshold, and the features
    inside ``[min, max]`` (a clipped feature would not reach its value)."""
    above = factor.obstacle_above
    side = "below" if above else "above"
    limit = _free_limit(factor, threshold)
    if not factor.breaks(np.float64(limit), spec.mean):  # mean not strictly on the free side
        raise InputError(
            f"{name}.mean",
            f"{spec.mean} is not {side} the obstacle threshold {threshold}: the whole "
            "background would be an obstacle",
        )
    bound, key = (spec.min, "min") if above else (spec.max, "max")
    if bound is not None and not factor.breaks(np.float64(limit), bound):
        raise InputError(
            f"{name}.{key}",
            f"{bound} is not {side} the obstacle threshold {threshold}: every cell would be "
            "an obstacle",
        )
    lo, hi = _bounds(spec, factor)
    if lo > hi:
        raise InputError(f"{name}.max", f"{hi} is below the lower bound {lo}")
    for i, feature in enumerate(spec.features):
        if not lo <= feature.value <= hi:
            raise InputError(
                f"{name}.features[{i}].value", f"{feature.value} lies outside [{lo}, {hi}]"
            )


MAX_CORRELATION_EXTENTS = 1000.0
"""Largest ``correlation_km`` in grid widths (2 R): beyond it the background is one ramp over
the airspace whose float32 values vary by ~1e-6 of their scale, and standardising it to
``std`` magnifies rounding (with ``std = 0`` any correlation is accepted)."""


def lattice_points(correlation_km: float, kind: str, extent_km: float) -> int:
    """Points of the finest noise lattice a synthetic ``kind`` field needs over a square grid
    ``extent_km`` wide (terrain's finest ridge octave sets it), computed without allocating."""
    finest = correlation_km * (min(RIDGE_OCTAVES) if kind == "elevation" else 1.0)
    spacing = finest / LATTICE_PER_CORRELATION
    reach = KERNEL_REACH * finest / np.sqrt(2.0) + 2.0 * spacing
    n = (extent_km + 2.0 * reach) / spacing + 2.0
    return int(min(n * n, 1e30))


def check_correlation(
    spec: SyntheticField, kind: str, radius_km: float, max_cells: int
) -> None:
    """Refuse a ``correlation_km`` whose noise lattice would exceed ``max_cells`` points (tiny
    against the grid) or that exceeds :data:`MAX_CORRELATION_EXTENTS` grid widths (huge:
    a ramp), before anything is allocated."""
    field = f"environment.{kind}.correlation_km"
    c = spec.correlation_km
    points = lattice_points(c, kind, 2.0 * radius_km)
    if points > max_cells:
        raise InputError(
            field,
            f"{c:g} km over a {2 * radius_km:g} km grid needs a noise lattice of {points:.3g} "
            f"points, more than limits.max_cells {max_cells:,}: use a longer correlation "
            "(or raise max_cells in [limits] / VASTPATH_MAX_CELLS)",
        )
    if spec.std > 0 and c > MAX_CORRELATION_EXTENTS * 2.0 * radius_km:
        raise InputError(
            field,
            f"{c:g} km is more than {MAX_CORRELATION_EXTENTS:g} times the {2 * radius_km:g} km "
            "grid: the field would be one ramp (use std = 0 for a constant field)",
        )
