"""The simulated world as arrays, and the tracker on a simulated frame with its ground truth."""
import numpy as np
import pytest

import clothsense


@pytest.fixture(scope="module")
def flat_cloth():
    return clothsense.simulate.scene("flat", "cloth", seed=3, spacing_m=0.04)


def test_a_flat_cloth_lies_on_the_table(flat_cloth):
    mesh = flat_cloth.garment_mesh(0)
    assert mesh["vertices"].shape[1] == 3 and mesh["faces"].dtype == np.int32
    kLayerM = 0.05  # a settled cloth stays within a few layers of the table
    assert mesh["vertices"][:, 2].min() > -0.001 and mesh["vertices"][:, 2].max() < kLayerM


def test_the_capture_shows_the_garment_and_its_true_height(flat_cloth):
    c = flat_cloth.capture(seed=1)
    assert c["color"].shape == c["depth_m"].shape + (3,)
    garment = c["mask"] == 1
    assert garment.sum() > 500
    assert 0 < np.median(c["height_m"][garment]) < 0.05
    again = flat_cloth.capture(seed=1)
    assert np.array_equal(c["depth_m"], again["depth_m"])  # same seed, same noise


def test_garments_carry_their_characteristics():
    for seed in range(1, 6):
        pants = clothsense.simulate.garment("pants", seed=seed)["characteristics"]
        socks = clothsense.simulate.garment("socks", seed=seed)["characteristics"]
        assert "inseam" in pants and "elastic_band" in socks  # every pair of pants has an inseam, socks a band
        assert "collar" not in pants and "inseam" not in socks  # not applicable to the category
    assert clothsense.simulate.garment("cloth", seed=1)["texture"].shape[2] == 3


def test_tracker_stays_on_a_static_cloth(flat_cloth):
    c = flat_cloth.capture(seed=2)
    mask = (c["mask"] == 1).astype(np.uint8) * 255
    tracker, first = clothsense.track.Tracker.start(c["color"], c["depth_m"], c["camera"], mask=mask)
    r = tracker.track(c["color"], c["depth_m"], mask=mask)
    assert not r["lost"]
    v = r["vertices"]
    assert v.shape == first["vertices"].shape and tracker.faces.shape[1] == 3
    kStaticMotionM = 0.005  # the same frame twice: the mesh barely moves
    assert np.abs(v - first["vertices"]).max() < kStaticMotionM
    # Vertices lie on the observed surface: their depth against the depth image at their projection.
    cam = c["camera"]
    x = np.round(v[:, 0] / v[:, 2] * cam.fx + cam.cx).astype(int)
    y = np.round(v[:, 1] / v[:, 2] * cam.fy + cam.cy).astype(int)
    inside = (x >= 0) & (x < cam.width) & (y >= 0) & (y < cam.height)
    z = c["depth_m"][y[inside], x[inside]]
    ok = z > 0
    kSurfaceTolM = 0.01  # Kinect noise and the mesh's smoothing
    assert np.median(np.abs(v[inside][ok, 2] - z[ok])) < kSurfaceTolM


def test_tracker_without_a_garment_raises(camera):
    color = np.full((240, 320, 3), 90, np.uint8)
    depth = np.zeros((240, 320), np.float32)
    with pytest.raises(clothsense.Error, match="no garment"):
        clothsense.track.Tracker.start(color, depth, camera)


def test_experiment_names_and_an_unknown_one():
    assert clothsense.experiment.names() == ["isolation", "hanging", "lying", "unfolding", "pose"]
    with pytest.raises(clothsense.Error, match="unknown experiment"):
        clothsense.experiment.run("nothing", "/tmp/clothsense-no-such-experiment")


def test_ctrl_c_stops_a_long_call_with_keyboard_interrupt(tmp_path):
    import os
    import signal
    import threading
    import time

    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        # ~30 s when not stopped (200 quick articles; the quick dataset's default 7 now take about 1 s)
        clothsense.simulate.dataset("lying", str(tmp_path / "lying"), count=200, quick=True)
    timer.join()
    kStopWithinS = 10  # the next progress report after the signal
    assert time.monotonic() - start < kStopWithinS


def test_dataset_on_two_threads_gives_the_bytes_of_one(tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    assert clothsense.simulate.dataset("lying", str(one), seed=3, count=1, quick=True, threads=1) == 2
    assert clothsense.simulate.dataset("lying", str(two), seed=3, count=1, quick=True, threads=2) == 2
    for name in ["index.json", "a0000_i1/000000.depth.png", "a0000_i1/000000.color.png"]:
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    with pytest.raises(clothsense.Error):
        clothsense.simulate.dataset("lying", str(tmp_path / "bad"), quick=True, threads=0)
