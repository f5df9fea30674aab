#!/usr/bin/env python3
"""Plan the next unfolding pull on a depth image of a cloth on a table, as a newcomer's first clothsense script.

    PYTHONPATH=build/python python3 examples/python/plan_pull.py [DEPTH_PNG CAMERA_JSON]

Without arguments it simulates a folded towel, captures it with the simulated overhead Kinect and plans on that.
The depth PNG is read with cv2 when it is installed (python3-opencv), else taken from the simulation.
"""
import sys

import clothsense


def depth_and_camera():
    if len(sys.argv) == 3:
        import cv2  # python3-opencv

        depth = cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED)  # 16-bit, units of camera.json's depth_scale
        if depth is None:
            sys.exit(f"cannot read {sys.argv[1]}")
        camera, depth_scale = clothsense.read_camera(sys.argv[2])
        return depth, camera, depth_scale
    world = clothsense.simulate.scene("fold", "cloth", seed=4, spacing_m=0.03)
    capture = world.capture(seed=1)
    return capture["depth_m"], capture["camera"], 1000.0


def main():
    depth, camera, depth_scale = depth_and_camera()
    plan = clothsense.unfold.plan(depth=depth, camera=camera, depth_scale=depth_scale, overlay=True)
    print(f"cloth: {plan['cloth_pixels']} px, PC_flat {plan['pc_flat']:.1%}; {plan['note']}")
    pull = plan["pull"]
    if pull is None:
        print("nothing to pull")
        return
    print(f"grasp at pixel {pull['grasp_px']}, world {pull['grasp_point_m'].round(3)} m; "
          f"pull {pull['distance_m'] * 100:.1f} cm at {pull['direction_deg']:.0f} deg "
          f"({'toward' if pull['toward_centroid'] else 'away from'} the centroid)")
    try:
        import cv2

        cv2.imwrite("plan_overlay.png", plan["overlay"])
        print("wrote plan_overlay.png")
    except ImportError:
        pass


if __name__ == "__main__":
    main()
