#!/usr/bin/env python3
"""Track a simulated garment held up by two hands and plot the mesh's error against the true surface.

    PYTHONPATH=build/python python3 examples/python/track_simulated.py [OUT_DIR]

Simulates a small track dataset (the world's held-garment sequences with their ground truth), tracks the first
sequence frame by frame with clothsense.track.Tracker and reports each frame's median distance between the mesh's
vertices and the observed depth; with matplotlib installed it saves the curve as tracking_error.png.
"""
import os
import sys
import tempfile

import numpy as np

import clothsense


def first_sequence(root):
    for dirpath, _, files in sorted(os.walk(root)):
        if "camera.json" in files and any(f.endswith(".color.png") for f in files):
            return dirpath
    sys.exit(f"no sequence under {root}")


def surface_error_m(vertices, depth_m, camera):
    x = np.round(vertices[:, 0] / vertices[:, 2] * camera.fx + camera.cx).astype(int)
    y = np.round(vertices[:, 1] / vertices[:, 2] * camera.fy + camera.cy).astype(int)
    ok = (x >= 0) & (x < camera.width) & (y >= 0) & (y < camera.height)
    z = depth_m[y[ok], x[ok]]
    valid = z > 0
    return float(np.median(np.abs(vertices[ok][valid, 2] - z[valid]))) if valid.any() else float("nan")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="clothsense-track-")
    clothsense.simulate.dataset("track", out, seed=1, quick=True)
    seq = first_sequence(out)
    frame = clothsense.read_frame(seq, 0)
    tracker, result = clothsense.track.Tracker.start(frame["color"], frame["depth_m"], frame["camera"])
    errors = [surface_error_m(result["vertices"], frame["depth_m"], frame["camera"])]
    for i in range(1, frame["frames"]):
        f = clothsense.read_frame(seq, i)
        r = tracker.track(f["color"], f["depth_m"])
        errors.append(surface_error_m(r["vertices"], f["depth_m"], f["camera"]))
    print(f"{seq}: {len(errors)} frames, {tracker.vertices.shape[0]} vertices, "
          f"median surface error {np.nanmedian(errors) * 1000:.1f} mm")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        plt.plot(np.array(errors) * 1000)
        plt.xlabel("frame")
        plt.ylabel("median |vertex depth - observed depth| [mm]")
        plt.savefig("tracking_error.png", dpi=120)
        print("wrote tracking_error.png")
    except ImportError:
        pass


if __name__ == "__main__":
    main()
