"""Where a gait library's (or one reference's) casual references pass one leg through the other (kinematically).

For every reachable grid point of the library, each frame of its cycle is posed (the base level at its height and
heading, the joints at the cycle's angles) and MuJoCo's collision detection measures the deepest contact between
a left-leg and a right-leg geom (:func:`gaitref.simulation.scene.legs_overlap_m`). Prints, per (vx, vy) row of the
grid, the frames of the cycle with the legs overlapping and the deepest overlap [mm] at each wz, and the totals;
``--json`` writes every point's figures. A reference that overlaps asks the robot for a posture it cannot take:
an episode started in it (reference state initialisation) begins with the legs pushed apart. Given a reference
file (``gaitref make``) instead, it prints the share of its frames with the legs overlapping and the deepest overlap.

    python bench/legs_overlap.py lib.npz --json overlap.json
    python bench/legs_overlap.py ref.npz --json overlap.json
"""

from __future__ import annotations

import argparse
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("library", type=Path, help="a gait library (gaitref make --grid ...) or a reference (gaitref make)")
    ap.add_argument("--json", type=Path, default=None, help="write every grid point's figures here")
    args = ap.parse_args()

    from gaitref.atomic import write_json_atomic
    from gaitref.authoring.library import AXES, is_library, load_with_robot
    from gaitref.errors import GaitrefError
    from gaitref.simulation.scene import SceneIndex, build_model, legs_overlap_m

    try:
        lib, robot = load_with_robot(args.library)
    except GaitrefError as e:
        raise SystemExit(f"legs_overlap.py: {e}") from None
    model = build_model(robot)
    index = SceneIndex(model, robot)
    if not is_library(args.library):
        depth = legs_overlap_m(model, index, lib.base_pos, lib.base_yaw, lib.joint_pos)
        g = lib.meta["gait"]
        print(f"{args.library} (vx {g['vx']:+g}, vy {g['vy']:+g}, wz {g['wz']:+g}): the legs overlap in "
              f"{int((depth > 0).sum())} of {len(depth)} frames ({(depth > 0).mean() * 100:.0f} %), by up to "
              f"{depth.max() * 1000:.1f} mm")
        if args.json is not None:
            write_json_atomic(args.json, {"reference": str(args.library), "gait": g, "overlap_m": depth.tolist()})
        return
    wz = lib.axes["wz"]
    points = []
    print(f"{args.library}: frames of the {lib.frames}-frame cycle with the legs overlapping / the deepest overlap "
          f"[mm], per wz = {', '.join(f'{w:+g}' for w in wz)} rad/s ('--': unreachable)")
    for ix, vx in enumerate(lib.axes["vx"]):
        for iy, vy in enumerate(lib.axes["vy"]):
            cells = []
            for iz, w in enumerate(wz):
                if not lib.reachable[ix, iy, iz]:
                    cells.append("   --  ")
                    continue
                c = {k: v[ix, iy, iz] for k, v in lib.cycles.items()}
                depth = legs_overlap_m(model, index, c["base_pos"], c["base_yaw"], c["joint_pos"])
                n = int((depth > 0).sum())
                points.append({"command": [float(vx), float(vy), float(w)], "frames_overlapping": n,
                               "max_overlap_m": float(depth.max())})
                cells.append(f"{n:2d}/{depth.max() * 1000:4.1f}")
            print(f"  vx {vx:+.2f} vy {vy:+.2f}: {' '.join(cells)}")
    bad = [p for p in points if p["frames_overlapping"]]
    line = f"{len(bad)} of {len(points)} reachable points overlap"
    if bad:
        at = ", ".join(f"{v:g}" for v in sorted({abs(p["command"][1]) for p in bad}))
        line += f", deepest {max(p['max_overlap_m'] for p in bad) * 1000:.1f} mm; at |vy| = {at} m/s"
    print(line)
    if args.json is not None:
        write_json_atomic(args.json, {"library": str(args.library), "axes": {a: lib.axes[a].tolist() for a in AXES},
                                      "frames": lib.frames, "gait": lib.meta["gait"], "points": points})


if __name__ == "__main__":
    main()
