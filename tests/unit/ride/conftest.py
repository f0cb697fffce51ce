"""Small rides simulated into the phone logger's format (the package's own generator)."""

from __future__ import annotations

import pytest

from escooter_rs.ride.synthetic import write_simulated_ride


@pytest.fixture(scope="session")
def small_ride(tmp_path_factory):
    """A 120 m ride over a class B road at 6 and 8 km/h, phone tilted 16°, 200 Hz with jitter."""
    folder = tmp_path_factory.mktemp("rides") / "small"
    write_simulated_ride(folder, road_class="B", speeds_kmh=(6.0, 8.0), leg_m=60.0, seed=5)
    return folder
