"""The 26-direction posture digitizer (Sec. III-B)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfo_bt.model.posture import (
    POSSIBLE_POSTURES,
    Direction,
    body_frame,
    digitize,
    direction_matrix,
    direction_vector,
    filter_implausible,
    is_possible,
)


def test_there_are_26_named_directions():
    names = {d.value for d in Direction}
    assert len(names) == 26
    assert {"forward-middle", "left-backward-high", "right-forward-low", "place-high", "place-low"} <= names


@pytest.mark.parametrize("code", list(Direction), ids=lambda d: d.value)
def test_each_direction_digitizes_to_itself(code):
    v = direction_vector(code)
    assert np.isclose(np.linalg.norm(v), 1.0)
    assert digitize(v) == code


def test_names_follow_the_body_frame():
    assert np.allclose(direction_vector("forward-middle"), [1, 0, 0], atol=1e-12)
    assert np.allclose(direction_vector("left-middle"), [0, 1, 0], atol=1e-12)
    assert np.allclose(direction_vector("place-high"), [0, 0, 1])
    assert direction_vector("right-forward-low")[1] < 0 and direction_vector("right-forward-low")[2] < 0


def test_pole_offset_keeps_off_the_singularity():
    v = direction_vector("place-high", pole_offset_deg=5.0)
    assert np.isclose(np.degrees(np.arccos(v[2])), 5.0) and digitize(v).value == "place-high"


unit = st.tuples(*(st.floats(-1, 1, allow_nan=False),) * 3).filter(lambda v: np.linalg.norm(v) > 1e-3)


@settings(max_examples=300, deadline=None)
@given(unit)
def test_random_vector_takes_largest_dot_product(v):
    codes, m = direction_matrix()
    u = np.asarray(v) / np.linalg.norm(v)
    got = digitize(u)
    assert float(m[codes.index(got)] @ u) >= float(np.max(m @ u)) - 1e-12


def test_zero_or_nan_vector_is_refused():
    with pytest.raises(ValueError):
        digitize([0, 0, 0])
    with pytest.raises(ValueError):
        digitize([np.nan, 0, 1])


def test_body_frame_from_spine_and_shoulders():
    # A person facing world -y has their own left toward world +x.
    r = body_frame(np.zeros(3), np.array([0, 0, 0.5]), np.array([0.2, 0, 0.45]), np.array([-0.2, 0, 0.45]))
    assert np.allclose(r[:, 0], [0, -1, 0]) and np.allclose(r[:, 1], [1, 0, 0]) and np.allclose(r[:, 2], [0, 0, 1])


def test_table_of_possible_postures_rejects_folded_back_forearm():
    assert is_possible("right", "forward-middle", "forward-middle")
    assert not is_possible("right", "forward-middle", "backward-middle")  # elbow bent past 150°
    assert "left-backward-middle" not in {c.value for c in POSSIBLE_POSTURES["right"]}
    upper, fore = filter_implausible("right", direction_vector("forward-middle"), np.array([-1.0, 0.0, 0.05]))
    assert is_possible("right", upper, fore)
