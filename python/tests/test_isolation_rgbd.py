"""Isolation on RGB-D without a pose: the support-plane foreground of the defaults against [Diss]'s border rule
(Options.diss()), on a constructed frame whose answer is known."""
import numpy as np
import pytest

import clothsense


def border_box_frame(camera):
    """A grey table 1.0 m from the camera with a red box 5 cm nearer that runs off the right border (rows 70..169)."""
    color = np.full((240, 320, 3), 90, np.uint8)
    depth = np.full((240, 320), 1000, np.uint16)  # millimetres
    color[70:170, 160:] = (30, 30, 200)
    depth[70:170, 160:] = 950
    return color, depth


def test_diss_preset_and_defaults_differ_where_they_say():
    ours, diss = clothsense.isolate.Options(), clothsense.isolate.Options.diss()
    assert (ours.foreground, diss.foreground) == ("plane", "border")
    assert (ours.min_clearance_px, diss.min_clearance_px) == (3, 0)
    assert (ours.stereo_engine, diss.stereo_engine) == ("bm", "bm")
    assert (ours.uniqueness_ratio, diss.uniqueness_ratio) == (15, 0)
    assert (ours.speckle_window_px, diss.speckle_window_px) == (100, 0)
    assert (ours.min_texture, diss.min_texture) == (0, 0)
    with pytest.raises(clothsense.Error, match="plane or border"):
        ours.foreground = "sky"


def test_the_default_grasps_a_box_on_the_border_and_the_border_rule_cannot(camera):
    color, depth = border_box_frame(camera)
    r = clothsense.isolate.rgbd(color, depth, camera)
    assert r["support"]["source"] == "fitted"
    assert r["grasp"] is not None and r["no_top"] is None
    x, y = r["grasp"]["pixel"]
    assert x >= 160 and 70 <= y < 170  # on the box
    assert r["grasp"]["depth_m"] == pytest.approx(0.95, abs=0.002)
    # [Diss]'s foreground: the table and the box both touch the border, so neither is foreground; what is left are
    # the 1-px strips of blended colour along the box's edge, and [Diss]'s method grasps one of them.
    d = clothsense.isolate.rgbd(color, depth, camera, options=clothsense.isolate.Options.diss())
    assert d["grasp"] is None or d["grasp"]["clearance_px"] < 3
    # The border rule with the defaults' clearance guard: no item, and the JSON says why.
    o = clothsense.isolate.Options()
    o.foreground = "border"
    b = clothsense.isolate.rgbd(color, depth, camera, options=o)
    assert b["grasp"] is None
    assert b["no_top"]["reason"] in ("no_foreground", "too_thin") and b["no_top"]["message"]
