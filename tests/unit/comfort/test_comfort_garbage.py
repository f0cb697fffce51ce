"""Garbage into every public comfort function: only EscooterError / ValueError / TypeError come out."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import escooter_rs as es

junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5),
    st.just(np.zeros((2, 3, 4))),
    st.just(np.array([], dtype=float)),
)

CALLS = [
    lambda x, y: es.comfort(x, y),
    lambda x, y: es.comfort(np.zeros(300), 250.0, x),
    lambda x, y: es.comfort(np.zeros(300), 250.0, integration_time_s=x, exposure_s=y),
    lambda x, y: es.frequency_weighted(x, y),
    lambda x, y: es.weighting_magnitude(x, y),
    lambda x, y: es.weighting_magnitude([1.0], "Wk", fs_hz=x),
    lambda x, y: es.weighting_sos(x, y),
    lambda x, y: es.comfort_classes(x),
    lambda x, y: es.comfort_colour(x),
    lambda x, y: es.health_zone(x, y),
    lambda x, y: es.combined_value(x, y),
    lambda x, y: es.WeightingFilter(x, y),
    lambda x, y: es.ComfortMeter("Wk", 500.0).push(x),
]


@settings(max_examples=150, deadline=None)
@given(i=st.integers(0, len(CALLS) - 1), x=junk, y=junk)
def test_garbage_raises_only_package_or_value_or_type_errors(i: int, x: object, y: object) -> None:
    try:
        CALLS[i](x, y)
    except (es.EscooterError, ValueError, TypeError):
        pass
