"""Shared fixtures: constructed frames with known answers, and the real frames of ../shared/data."""
import os

import numpy as np
import pytest

import clothsense

SHARED_DATA = os.environ.get("CLOTHSENSE_SHARED_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data"))


@pytest.fixture
def camera():
    return clothsense.Camera(fx=525, fy=525, cx=159.5, cy=119.5, width=320, height=240)


@pytest.fixture
def box_frame(camera):
    """A grey table 1.0 m from the camera with a red box 5 cm nearer, columns 100..219, rows 70..169."""
    color = np.full((240, 320, 3), 90, np.uint8)
    depth = np.full((240, 320), 1000, np.uint16)  # millimetres
    color[70:170, 100:220] = (30, 30, 200)
    depth[70:170, 100:220] = 950
    return color, depth, camera


@pytest.fixture
def shared_data():
    if not os.path.isdir(SHARED_DATA):
        pytest.skip("../shared/data is not there")
    return SHARED_DATA
