"""Runs, decimation and orbit strips: global sample numbers make them blocking-independent."""

from __future__ import annotations

import numpy as np
import pytest

from rig_nodes.msgs import SampleBlockData
from rig_nodes.viz.options import ViewOptions, orbit_geometry, stride
from rig_nodes.viz.streams import OrbitBuilder, contiguous_runs, kept

DT = 5e-5


def block(first: int, n: int, channels=("a_x", "a_y"), seq=0) -> SampleBlockData:
    idx = np.arange(first, first + n, dtype=float)
    samples = np.column_stack([idx + 0.25 * c for c in range(len(channels))])
    return SampleBlockData(round(first * DT * 1e9), "", seq, DT, tuple(channels),
                           ("um",) * len(channels), samples)


def test_runs_join_touching_blocks_and_split_at_gaps():
    blocks = [block(2000, 1000), block(0, 1000), block(1000, 1000), block(5000, 500)]
    runs = contiguous_runs(blocks)
    assert [(r.first_index, r.n) for r in runs] == [(0, 3000), (5000, 500)]
    np.testing.assert_array_equal(runs[0].samples[:, 0], np.arange(3000))
    np.testing.assert_allclose(runs[1].times[0], 5000 * DT)


def test_runs_take_only_new_samples_from_repeats_and_split_on_layout_change():
    blocks = [block(0, 1000), block(0, 1000), block(500, 1000), block(1500, 500, ("b_x",))]
    runs = contiguous_runs(blocks)
    assert [(r.first_index, r.n, r.channel_names) for r in runs] == [
        (0, 1500, ("a_x", "a_y")), (1500, 500, ("b_x",))]
    np.testing.assert_array_equal(runs[0].samples[:, 0], np.arange(1500))


@pytest.mark.parametrize("first", [0, 1, 3, 4, 1001])
def test_kept_samples_are_the_global_multiples_of_the_stride(first):
    idx = first + np.arange(37)[kept(first, 37, 4)]
    assert np.all(idx % 4 == 0)
    assert len(idx) == len([i for i in range(first, first + 37) if i % 4 == 0])


def test_stride_from_rates():
    assert stride(5000.0, 20000.0) == 4
    assert stride(0.0, 20000.0) == 1 and stride(30000.0, 20000.0) == 1
    assert orbit_geometry(ViewOptions(), 20000.0) == (1000, 2000, 8)


def xy_stream(n):
    t = np.arange(n) * DT
    return np.column_stack([np.cos(2 * np.pi * 50 * t), np.sin(2 * np.pi * 50 * t)])


@pytest.mark.parametrize("cuts", [[], [1], [999, 1000, 1001], [137, 2500, 2501, 4999],
                                  list(range(250, 6000, 250))])
def test_orbit_strips_do_not_depend_on_the_blocking(cuts):
    xy = xy_stream(6000)
    whole = OrbitBuilder(1000, 2000, 8).push(0, xy)
    b = OrbitBuilder(1000, 2000, 8)
    parts = [b.push(a, xy[a:z]) for a, z in zip([0, *cuts], [*cuts, 6000])]
    e = np.concatenate([p[0] for p in parts])
    strips = np.concatenate([p[1] for p in parts])
    np.testing.assert_array_equal(e, whole[0])
    np.testing.assert_array_equal(strips, whole[1])


def test_orbit_strip_holds_the_last_window_of_samples_at_the_stride():
    xy = xy_stream(6000)
    e, strips = OrbitBuilder(1000, 2000, 8).push(0, xy)
    assert list(e) == [1999, 2999, 3999, 4999, 5999]   # 999 lacks 0.1 s of history
    assert strips.shape == (5, 250, 2)
    idx = e[2] - 8 * np.arange(249, -1, -1)
    np.testing.assert_array_equal(strips[2], xy[idx])
    # 50 Hz for 0.1 s: five closed circles of radius 1
    np.testing.assert_allclose(np.hypot(*strips[2].T), 1.0)


def test_orbit_history_is_cleared_by_a_gap():
    xy = xy_stream(8000)
    b = OrbitBuilder(1000, 2000, 8)
    e1, _ = b.push(0, xy[:3000])
    e2, s2 = b.push(4000, xy[4000:8000])          # samples 3000..3999 missing
    assert list(e1) == [1999, 2999]
    assert list(e2) == [5999, 6999, 7999]         # 4999 would span the gap
    np.testing.assert_array_equal(s2[0], xy[5999 - 8 * np.arange(249, -1, -1)])
