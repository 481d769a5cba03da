"""The on-disk expectation store: a rerun of the same scene is served from disk with the same
arrays, and any change to the scene or the declared precision misses (renders again)."""
import dataclasses

import numpy as np

import reference
from conformance.contract.precision import Precision
from conformance.contract.scene import Draw, Mesh, Pass, Scene, Target
from conformance.harness import expectation_store
from conformance.harness.evaluate import ReferenceCache


def _scene(x=0.5):
    tri = Mesh(positions=[[-0.5, -0.5, 0.5], [x, -0.5, 0.5], [0.0, 0.5, 0.5]])
    return Scene(target=Target(width=16, height=16), passes=(Pass(draws=(Draw(mesh=tri, shading="unlit"),)),))


def _counting(monkeypatch):
    calls = []
    real = reference.render

    def render(scene, precision=None, **kwargs):
        calls.append(scene.content_hash())
        return real(scene, precision, **kwargs)
    monkeypatch.setattr(reference, "render", render)
    return calls


def test_a_rerun_is_served_from_disk_and_a_changed_scene_misses(tmp_path, monkeypatch):
    calls = _counting(monkeypatch)
    store = expectation_store.ExpectationStore(tmp_path)
    p = Precision()
    first = ReferenceCache(store=store).get(_scene(), p)
    assert len(calls) == 1 and list(tmp_path.rglob("*.npz"))

    again = ReferenceCache(store=store).get(_scene(), p)          # a new run: empty memory
    assert len(calls) == 1 and again.info["expectation_cache"] == "hit"
    for name in expectation_store.ARRAYS:
        a, b = getattr(first, name), getattr(again, name)
        assert (a is None) == (b is None), name
        if a is not None:
            assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True), name
    assert again.color_step == first.color_step

    moved = ReferenceCache(store=store).get(_scene(x=0.9), p)     # one vertex moved: a miss
    assert len(calls) == 2 and not np.array_equal(moved.color, first.color)
    ReferenceCache(store=store).get(_scene(), dataclasses.replace(p, subpixel_bits=p.subpixel_bits + 1))
    assert len(calls) == 3                                        # another precision: a miss
    ReferenceCache(store=store).get(_scene(), p, ties="any")
    assert len(calls) == 4                                        # another tie rule: a miss


def test_a_damaged_entry_is_a_miss_and_off_turns_the_store_off(tmp_path, monkeypatch):
    calls = _counting(monkeypatch)
    store = expectation_store.ExpectationStore(tmp_path)
    ReferenceCache(store=store).get(_scene(), Precision())
    for path in tmp_path.rglob("*.npz"):
        path.write_bytes(b"not an npz")
    ReferenceCache(store=store).get(_scene(), Precision())
    assert len(calls) == 2

    monkeypatch.setenv(expectation_store.ENV, "off")
    assert expectation_store.default_store() is None
    monkeypatch.setenv(expectation_store.ENV, str(tmp_path / "elsewhere"))
    assert expectation_store.default_store().root == tmp_path / "elsewhere"
