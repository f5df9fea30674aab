"""Each skill on constructed input whose answer is known by construction, and on the shared real frames."""
import numpy as np
import pytest

import clothsense


def test_isolation_grasps_the_near_box_at_its_centre(box_frame):
    color, depth, camera = box_frame
    # With [Diss]'s settings the segmentation leaves 1-px slivers along the box's edges (the smoothed colour step),
    # each as near as the box, and a sliver can win; leaving out regions thinner than 5 px keeps the box.
    options = clothsense.isolate.Options()
    options.min_clearance_px = 5
    r = clothsense.isolate.rgbd(color, depth, camera, options=options)
    assert r["grasp"] is not None
    x, y = r["grasp"]["pixel"]
    # The distance-transform maximum of a 120 x 100 box lies on its centre line, at least 45 px inside.
    kCentreTolPx = 12  # the maximum is a ridge along the long axis; chamfer distances round
    assert abs(y - 119.5) <= 2 and abs(x - 159.5) <= kCentreTolPx
    assert r["grasp"]["depth_m"] == pytest.approx(0.95, abs=0.002)
    top = r["top_mask"]
    assert top[y, x] == 255 and 0.9 < (top > 0).sum() / (120 * 100) < 1.1


def test_isolation_options_name_the_stereo_engine_and_refuse_others():
    options = clothsense.isolate.Options()
    assert options.stereo_engine == "bm"  # OpenCV's StereoBM
    options.stereo_engine = "sad"
    options.uniqueness_ratio = 20
    assert (options.stereo_engine, options.uniqueness_ratio) == ("sad", 20)
    with pytest.raises(clothsense.Error, match="sad, bm or sgbm"):
        options.stereo_engine = "census"
    assert options.stereo_engine == "sad"


def test_isolation_on_every_real_frame_returns_a_grasp_in_the_image_or_none(shared_data):
    for i in range(5):
        f = clothsense.read_frame(shared_data + "/open3d-rgbd", i)
        r = clothsense.isolate.rgbd(f["color"], f["depth_m"], f["camera"])
        if r["grasp"] is not None:
            x, y = r["grasp"]["pixel"]
            assert 0 <= x < 640 and 0 <= y < 480 and r["top_mask"][y, x] == 255


def test_pc_flat_of_a_constructed_height_image():
    h = np.zeros((100, 100), np.float32)
    h[:, :50] = 0.003  # one layer: below mu
    h[:, 50:] = 0.012  # a fold: above mu = 8 mm
    assert clothsense.unfold.pc_flat(h, mu_m=0.008) == pytest.approx(0.5)


def test_unfolding_plan_grasps_the_cloth_and_pulls_within_the_table():
    h = np.zeros((240, 320), np.float32)
    h[60:180, 80:240] = 0.003
    h[60:180, 160:240] = 0.006  # the right half folded over: two layers
    p = clothsense.unfold.plan(height_m=h, pixel_size_m=0.002)
    assert p["pull"] is not None
    gx, gy = p["pull"]["grasp_px"]
    assert p["cloth_mask"][gy, gx] == 255
    assert p["cloth_pixels"] == 120 * 160
    assert p["pull"]["grasp_point_m"][2] == pytest.approx(h[gy, gx], abs=1e-6)


def test_unfolding_phase1_direction_zero_pulls_toward_the_image_bottom():
    h = np.zeros((200, 200), np.float32)
    h[50:150, 50:150] = 0.003
    p = clothsense.unfold.plan(height_m=h, phase=1, direction=0)
    assert p["pull"]["direction_deg"] == pytest.approx(0.0)
    assert p["pull"]["target_px"][1] > p["pull"]["grasp_px"][1]


def test_unfolding_needs_exactly_one_input():
    with pytest.raises(clothsense.Error, match="exactly one"):
        clothsense.unfold.plan()


def test_options_carry_the_cpp_defaults():
    assert clothsense.unfold.Options().peak_fraction == 0.9
    assert clothsense.isolate.Options().min_region_fraction == pytest.approx(0.0004)
    o = clothsense.track.Options()
    assert (o.lambda_c, o.lambda_b, o.lambda_d) == pytest.approx((1.3, 0.8, 0.6))


def test_the_diss_preset_switches_the_tracker_departures_off():
    default, diss = clothsense.track.Options(), clothsense.track.Options.diss()
    assert default.correspondence_source == clothsense.track.CorrespondenceSource.FLOW
    assert default.predict_rigid and default.predict_translation and default.stable_alpha
    assert diss.correspondence_source == clothsense.track.CorrespondenceSource.FEATURES
    assert not (diss.predict_rigid or diss.predict_translation or diss.stable_alpha)
    assert (diss.lambda_c, diss.lambda_b, diss.lambda_d) == pytest.approx((1.3, 0.8, 0.6))  # [Diss §5.5]
    assert clothsense.unfold.Options.diss().peak_fraction == 0.9


def test_a_preset_that_is_not_known_is_refused(tmp_path):
    with pytest.raises(clothsense.Error, match="preset"):
        clothsense.classify.HangingClassifier.train(str(tmp_path), preset="best")
    with pytest.raises(clothsense.Error, match="preset"):
        clothsense.classify.LyingClassifier.train(str(tmp_path), preset="best")
