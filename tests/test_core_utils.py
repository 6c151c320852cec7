"""Atomic writes, registries, random state and the geodetic frame."""

import numpy as np
import pytest

from vastpath.atomic import atomic_path, write_text
from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.registry import Registry
from vastpath.rng import as_generator, spawn_seeds


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    write_text(target, "old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    write_text(target, "new")
    assert target.read_text() == "new"
    assert target.stat().st_mode & 0o777 == 0o666 & ~_umask()


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_registry_rejects_collisions_and_names_unknown():
    reg: Registry[int] = Registry("thing")
    reg.register("a")(1)
    with pytest.raises(ValueError, match="twice"):
        reg.register("a")(2)
    with pytest.raises(InputError, match="known: a"):
        reg.get("b")
    assert reg.get("a") == 1 and "a" in reg and list(reg) == ["a"]


def test_rng_helpers_are_deterministic():
    assert as_generator(5).random() == as_generator(5).random()
    g = np.random.default_rng(1)
    assert as_generator(g) is g
    a, b = spawn_seeds(7, 2)
    assert as_generator(a).random() != as_generator(b).random()
    assert as_generator(spawn_seeds(7, 2)[1]).random() == as_generator(b).random()
    ss = np.random.SeedSequence(11)
    first = [g.random() for g in as_generator(ss).spawn(2)]
    assert [g.random() for g in as_generator(ss).spawn(2)] == first  # ss itself is not advanced
    with pytest.raises(InputError, match="seed: must be a non-negative integer, got -3"):
        as_generator(-3)


def test_frame_round_trip_and_equidistance():
    f = Frame(31.0, 88.0)
    lat, lon = f.to_latlon(np.array([0.0, 300.0]), np.array([0.0, -400.0]))
    assert np.isclose(lat[0], 31.0) and np.isclose(lon[0], 88.0)
    x, y = f.from_latlon(lat, lon)
    assert np.allclose(x, [0.0, 300.0], atol=1e-6) and np.allclose(y, [0.0, -400.0], atol=1e-6)
    # azimuthal equidistant: the local distance to the target is the geodesic distance
    from pyproj import Geod

    _, _, dist_m = Geod(ellps="WGS84").inv(88.0, 31.0, lon[1], lat[1])
    assert np.isclose(dist_m / 1e3, 500.0, rtol=1e-6)
