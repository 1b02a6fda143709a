"""workspace.design.cylinders part by part against loops written here: every layer range's disc and its axis,
the anchored ranges and their order, the shortest heights asked for, the ties, the masks of a cylinder and of a
usable set's answer, and the checks of ``bottom``."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from workspace.design import cylinders as cy
from workspace.errors import ParameterError


def _disc_by_loop(layer):
    """(r2, iy, ix) of the largest disc of grid points inside the 2-D set, at its first centre in raster order."""
    ny, nx = layer.shape
    best = (-1, None, None)
    for iy, ix in itertools.product(range(ny), range(nx)):
        if not layer[iy, ix]:
            continue
        # the largest r2 = i^2 + j^2 with every grid point within it inside (outside the grid is outside)
        for r2 in sorted({i * i + j * j for i in range(max(ny, nx) + 1) for j in range(max(ny, nx) + 1)}):
            inside = all(
                0 <= iy + dy < ny and 0 <= ix + dx < nx and layer[iy + dy, ix + dx]
                for dy in range(-int(r2**0.5) - 1, int(r2**0.5) + 2)
                for dx in range(-int(r2**0.5) - 1, int(r2**0.5) + 2)
                if dy * dy + dx * dx <= r2
            )
            if not inside:
                break
            if r2 > best[0]:
                best = (r2, iy, ix)
    return best


def _ranges_by_loop(usable, bottom=None, least_height=0):
    """Every (top, bottom) with a non-empty common set, by top then bottom, with its disc by the loop above."""
    nz = usable.shape[0]
    out = []
    for top in range(nz):
        for bot in range(top, nz):
            if bottom is not None and bot != bottom:
                continue
            layer = usable[top : bot + 1].all(axis=0)
            if layer.any() and bot - top >= least_height:
                out.append((top, bot, *_disc_by_loop(layer)))
    return out


sets = arrays(bool, st.tuples(st.integers(1, 3), st.integers(1, 6), st.integers(1, 7)))


@settings(max_examples=60, deadline=None)
@given(sets, st.integers(0, 2), st.integers(0, 2))
def test_every_range_and_its_axis_against_a_loop(usable, bottom, least_height):
    # a set anywhere in the grid (away from its origin too): the axis is the grid's, not the box's
    got = [(c.top, c.bottom, c.radius2, c.iy, c.ix) for c in cy.largest_cylinders(usable, least_height=least_height)]
    assert got == _ranges_by_loop(usable, least_height=least_height)
    if bottom < usable.shape[0]:
        anchored = cy.largest_cylinders(usable, bottom=bottom, least_height=least_height)
        got = [(c.top, c.bottom, c.radius2, c.iy, c.ix) for c in anchored]
        assert got == _ranges_by_loop(usable, bottom, least_height)  # by top: the highest first


def test_a_set_away_from_the_origin_keeps_its_axis():
    usable = np.zeros((3, 9, 11), dtype=bool)
    usable[:, 4:9, 5:10] = True  # a 5 x 5 square touching the far edges
    for c in cy.largest_cylinders(usable) + cy.largest_cylinders(usable, bottom=2):
        assert (c.iy, c.ix, c.radius2) == (6, 7, 8)  # the corners of the square are in: 2^2 + 2^2
    anchored = cy.largest_cylinders(usable, bottom=2, least_height=1)
    assert [(c.top, c.bottom) for c in anchored] == [(0, 2), (1, 2)]


def test_ties_go_to_the_first_found():
    a, b = cy.Candidate(0, 2, 4, 1, 1), cy.Candidate(1, 3, 4, 5, 5)
    assert cy.volume_key(a) == cy.volume_key(b)
    assert cy.best_candidate([a, b], 10.0) is a and cy.best_candidate([b, a], 10.0) is b
    bigger = cy.Candidate(1, 3, 5, 5, 5)
    assert cy.best_candidate([a, bigger, b], 10.0) is bigger


@settings(max_examples=40, deadline=None)
@given(
    st.tuples(st.integers(1, 4), st.integers(1, 7), st.integers(1, 7)),
    st.integers(0, 3),
    st.integers(0, 3),
    st.integers(0, 12),
    st.integers(-1, 7),
    st.integers(-1, 7),
)
def test_the_mask_of_a_cylinder_against_a_loop(shape, top, height, r2, iy, ix):
    c = cy.Candidate(top, top + height, r2, iy, ix)
    mask = cy.candidate_mask(shape, c)
    assert mask.shape == shape and mask.dtype == bool
    for z, y, x in itertools.product(*(range(n) for n in shape)):
        assert mask[z, y, x] == (top <= z <= top + height and (y - iy) ** 2 + (x - ix) ** 2 <= r2)
    assert not cy.candidate_mask(shape, None).any()
    # its points from the disc's square alone: the mask's, in the grid's order
    for got, want in zip(cy.candidate_points(shape, c), np.nonzero(mask)):
        np.testing.assert_array_equal(got, want)


@settings(max_examples=40, deadline=None)
@given(sets, st.integers(0, 2), st.sampled_from([None, 10.0, 30.0]), st.sampled_from([None, 10.0]))
def test_the_answers_mask_against_a_loop(usable, bottom, min_d, min_h):
    step = 10.0
    bottom = bottom if bottom < usable.shape[0] else None
    # the loop's best: the largest volume (r2 x height), then r2, then height, the first found on ties
    best = None
    for top, bot, r2, iy, ix in _ranges_by_loop(usable, bottom):
        wide = min_d is None or 2 * r2**0.5 * step >= min_d * (1 - 1e-12)
        tall = min_h is None or (bot - top) * step >= min_h * (1 - 1e-12)
        key = (r2 * (bot - top), r2, bot - top)
        if wide and tall and (best is None or key > best[0]):
            best = (key, top, bot, r2, iy, ix)
    want = np.zeros(usable.shape, dtype=bool)
    if best is not None:
        _, top, bot, r2, iy, ix = best
        for z, y, x in itertools.product(*(range(n) for n in usable.shape)):
            want[z, y, x] = top <= z <= bot and (y - iy) ** 2 + (x - ix) ** 2 <= r2
    got = cy.answer_mask(usable, step, min_d, min_h, bottom)
    np.testing.assert_array_equal(got, want)
    assert not (got & ~usable).any()  # a cylinder of usable points only


@pytest.mark.parametrize("bottom", [3, -1, 1.0, True, "1"])
def test_a_bottom_outside_the_grid_is_refused(bottom):
    usable = np.ones((3, 4, 4), dtype=bool)
    with pytest.raises(ParameterError, match=r"^`bottom`: expected a layer index in \[0, 3\), got "):
        cy.largest_cylinders(usable, bottom=bottom)
    assert cy.largest_cylinders(usable, bottom=2)  # the deepest layer is one


def test_distances_found_already_give_the_same_ranges_and_others_are_refused():
    usable = np.zeros((4, 9, 11), dtype=bool)
    usable[:, 2:8, 3:10] = True
    usable[1, 4, 5] = usable[3, 6, 8] = False
    y0, y1, x0, x1 = cy.bounding_box(usable)
    found = cy.layer_distances(usable[:, y0:y1, x0:x1])
    for bottom in (None, 3):
        assert cy.largest_cylinders(usable, bottom, distances=found) == cy.largest_cylinders(usable, bottom)
    for bad in (cy.layer_distances(usable), found.astype(float), found.tolist()):  # the grid's, not the box's
        with pytest.raises(ParameterError, match=r"^`distances`: expected the int64 distances of the set's box"):
            cy.largest_cylinders(usable, distances=bad)


# sets whose layers repeat (a workspace's middle layers often lose nothing to the next): the ranges that differ
# only by such layers share one disc, found once
repeating = st.tuples(
    arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 7))), st.lists(st.integers(0, 2), min_size=2, max_size=5)
)


@settings(max_examples=60, deadline=None)
@given(repeating, st.integers(0, 4), st.integers(0, 2))
def test_ranges_over_repeated_layers_against_a_loop(base_and_holes, bottom, least_height):
    base, holes = base_and_holes
    # layer k is the base less a hole at one of three places (0: none): most ranges repeat a layer set
    usable = np.stack([base.copy() for _ in holes])
    for k, h in enumerate(holes):
        if h:
            usable[k].flat[(h * 7) % base.size] = False
    got = [(c.top, c.bottom, c.radius2, c.iy, c.ix) for c in cy.largest_cylinders(usable, least_height=least_height)]
    assert got == _ranges_by_loop(usable, least_height=least_height)
    if bottom < usable.shape[0]:
        anchored = cy.largest_cylinders(usable, bottom=bottom, least_height=least_height)
        got = [(c.top, c.bottom, c.radius2, c.iy, c.ix) for c in anchored]
        assert got == _ranges_by_loop(usable, bottom, least_height)


def test_a_repeated_layer_set_is_measured_once(monkeypatch):
    # the test above reaches the shared disc: five equal layers, 15 ranges, 5 distinct sets (one per top) of which
    # the disc is found once each; the anchored search one set for its 5 ranges
    calls = []
    real = cy.disc_of
    monkeypatch.setattr(cy, "disc_of", lambda *a: calls.append(a[1:3]) or real(*a))
    usable = np.ones((5, 6, 6), dtype=bool)
    found = cy.largest_cylinders(usable)
    assert len(found) == 15 and len(calls) == 5
    # by hand: the grid's edge is outside, so from (2, 2) every point within sqrt(8) is in and (-1, 2) is not
    assert {(c.radius2, c.iy, c.ix) for c in found} == {(8, 2, 2)}
    calls.clear()
    assert len(cy.largest_cylinders(usable, bottom=4)) == 5 and len(calls) == 1


@settings(max_examples=60, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 5), st.integers(1, 8), st.integers(1, 8))))
def test_the_layers_distances_are_each_layers_own(sets):
    # the layers side by side in one transform: each layer's squared distances are those of its own transform
    # (its edge outside), a layer's set and its distances' positive points are the same, and the distances of
    # an intersection are the least of its layers'
    from scipy import ndimage

    got = cy.layer_distances(sets)
    assert got.shape == sets.shape and got.dtype == np.int64
    for k, layer in enumerate(sets):
        padded = np.pad(layer, 1)
        want = np.rint(ndimage.distance_transform_edt(padded)[1:-1, 1:-1] ** 2).astype(np.int64)
        np.testing.assert_array_equal(got[k], want)
        np.testing.assert_array_equal(got[k] > 0, layer)
    both = sets.all(axis=0)
    np.testing.assert_array_equal(got.min(axis=0), cy.layer_distances(both[None])[0])
