"""Arrays in and out, and bad input as clothsense.Error with the library's message."""
import numpy as np
import pytest

import clothsense


def test_real_frame_arrives_as_numpy_arrays(shared_data):
    f = clothsense.read_frame(shared_data + "/open3d-rgbd", 0)
    assert f["color"].shape == (480, 640, 3) and f["color"].dtype == np.uint8
    assert f["depth_m"].shape == (480, 640) and f["depth_m"].dtype == np.float32
    assert f["frames"] == 5
    valid = f["depth_m"][f["depth_m"] > 0]
    assert 0.3 < np.median(valid) < 4.0  # a PrimeSense frame of a room, in metres


def test_uint16_depth_with_its_scale_equals_float_metres(box_frame):
    color, depth, camera = box_frame
    a = clothsense.isolate.rgbd(color, depth, camera, depth_scale=1000.0)
    b = clothsense.isolate.rgbd(color, depth.astype(np.float32) / 1000.0, camera)
    assert a["grasp"]["pixel"] == b["grasp"]["pixel"]
    assert a["grasp"]["depth_m"] == pytest.approx(b["grasp"]["depth_m"], abs=1e-6)  # float rounding of 950 / 1000


def test_a_non_contiguous_colour_array_is_read_as_its_values(box_frame):
    color, depth, camera = box_frame
    wide = np.zeros((240, 640, 3), np.uint8)
    wide[:, ::2] = color  # every other column: a strided view
    a = clothsense.isolate.rgbd(color, depth, camera)
    b = clothsense.isolate.rgbd(wide[:, ::2], depth, camera)
    assert a["grasp"] == b["grasp"]


@pytest.mark.parametrize(
    "color,depth,message",
    [
        (np.zeros((240, 320), np.uint8), np.ones((240, 320), np.float32), "color"),
        (np.zeros((240, 320, 3), np.float32), np.ones((240, 320), np.float32), "color"),
        (np.zeros((240, 320, 3), np.uint8), np.ones((240, 320, 2), np.float32), "depth"),
        (np.zeros((240, 320, 3), np.uint8), np.ones((240, 320), np.int64), "depth"),
        (np.zeros((240, 320, 3), np.uint8), np.ones((120, 160), np.float32), "frame"),
        (np.zeros((240, 320, 3), np.uint8), np.full((240, 320), np.nan, np.float32), "frame"),
    ],
)
def test_bad_arrays_raise_one_line_errors(camera, color, depth, message):
    with pytest.raises(clothsense.Error) as e:
        clothsense.isolate.rgbd(color, depth, camera)
    assert message in str(e.value) and "\n" not in str(e.value)


def test_camera_dict_with_a_missing_field_is_refused(box_frame):
    color, depth, _ = box_frame
    with pytest.raises(clothsense.Error, match="missing field 'fy'"):
        clothsense.isolate.rgbd(color, depth, {"fx": 525, "cx": 160, "cy": 120, "width": 320, "height": 240})


def test_missing_files_raise_errors_naming_them(tmp_path):
    with pytest.raises(clothsense.Error, match="no such folder"):
        clothsense.read_frame(str(tmp_path / "nothing"))
    with pytest.raises(clothsense.Error, match="nothing.model"):
        clothsense.classify.HangingClassifier.load(str(tmp_path / "nothing.model"))
    with pytest.raises(clothsense.Error, match="nothing.json"):
        clothsense.classify.LyingClassifier.load(str(tmp_path / "nothing.json"))


def test_output_images_own_their_memory(box_frame):
    color, depth, camera = box_frame
    r = clothsense.isolate.rgbd(color, depth, camera, overlay=True)
    overlay = r.pop("overlay")
    del r
    assert overlay.shape == (240, 320, 3) and overlay.dtype == np.uint8
    assert overlay.sum() > 0  # still readable after the result is gone
