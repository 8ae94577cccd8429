#!/usr/bin/env python3
"""Pose-convention oracle for the URScript backend.

Builds UR examples with `robotc build --target urscript`, reads every `movel` /
`rc_guarded_movel` pose `p[x, y, z, rx, ry, rz]` back, and compares it with
`robodk.robomath.Pose_2_UR` applied to the same TCP pose taken from `robotc ir --format
json` (position in mm and quaternion [w, x, y, z], converted by robodk's own
`quaternion_2_pose`). Positions must agree to 0.01 mm; rotation vectors must be equal to
1e-5 rad, except that at a half turn (where +v and -v are the same rotation) the two may
pick opposite signs: those are compared as rotations and counted.

Usage: python3 tests/urscript/oracle.py [path/to/robotc]
CI:    pip install robodk && python3 tests/urscript/oracle.py target/debug/robotc
"""

import json
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from robodk import robomath as rm

ROOT = Path(__file__).resolve().parents[2]
# (example, --robot or None, robot base in the cell: a translation in mm, no rotation)
CASES = [
    ("handover", None, (0.0, 0.0, 0.0)),
    ("regions", None, (0.0, 0.0, 200.0)),
    ("die_assembly", None, (0.0, 0.0, 200.0)),
    ("palette", "ur5e", (0.0, 0.0, 0.0)),
]
LINEAR_KINDS = {"move_linear", "retract", "guarded_move"}
# How far past the nominal contact a guarded move is commanded (robotc_geometry::contact).
OVERSHOOT_M = 0.015
POSE = re.compile(r"^\s*(movel|rc_guarded_movel)\(p\[([^\]]*)\]")


def run(cmd):
    return subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout


def emitted_poses(robotc, example, robot, out):
    args = [robotc, "build", f"examples/{example}/main.robo", "--target", "urscript", "-o", out]
    if robot:
        args += ["--robot", robot]
    run(args)
    script = next(Path(out).glob("*.script"))
    poses = []
    for line in script.read_text().splitlines():
        m = POSE.match(line)
        if m:
            poses.append([float(v) for v in m.group(2).split(",")])
    return poses


def ir_poses(robotc, example, robot):
    args = [robotc, "ir", f"examples/{example}/main.robo", "--format", "json"]
    if robot:
        args += ["--robot", robot]
    ir = json.loads(run(args))
    out = []
    for task in ir["tasks"]:
        prev = None
        for step in task["steps"]:
            for m in step["motions"]:
                sol = m.get("solution")
                if not sol:
                    continue
                tcp = sol["tcp_world"]
                pos = tcp["position_m"]
                if m["motion"]["kind"] == "guarded_move" and prev is not None:
                    # Sent OVERSHOOT_M past the verified (nominal) contact along the
                    # direction of travel; it stops on the force change
                    # (robotc_geometry::contact).
                    d = [a - b for a, b in zip(pos, prev)]
                    n = math.sqrt(sum(c * c for c in d))
                    if n > 1e-12:
                        tcp = dict(tcp, position_m=[a + OVERSHOOT_M * c / n for a, c in zip(pos, d)])
                if m["motion"]["kind"] in LINEAR_KINDS:
                    out.append(tcp)
                prev = pos
    return out


def rotation_angle_between(a, b):
    """The angle (rad) of the rotation between two rotation vectors (Rodrigues' formula)."""
    def mat(v):
        th = math.sqrt(sum(c * c for c in v))
        if th < 1e-12:
            return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        k = [c / th for c in v]
        c, s, t = math.cos(th), math.sin(th), 1 - math.cos(th)
        x, y, z = k
        return [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    ma, mb = mat(a), mat(b)
    trace = sum(ma[k][i] * mb[k][i] for i in range(3) for k in range(3))  # trace(Ma^T Mb)
    return math.acos(max(-1.0, min(1.0, (trace - 1) / 2)))


def main():
    robotc = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/debug/robotc")
    checked = half_turn_sign = 0
    failures = []
    for example, robot, base in CASES:
        with tempfile.TemporaryDirectory() as out:
            got = emitted_poses(robotc, example, robot, out)
        want = ir_poses(robotc, example, robot)
        if len(got) != len(want):
            failures.append(f"{example}: {len(got)} poses emitted, {len(want)} linear targets in the IR")
            continue
        for i, (g, w) in enumerate(zip(got, want)):
            pose = rm.quaternion_2_pose(w["quaternion_wxyz"])
            pose.setPos([w["position_m"][k] * 1000.0 - base[k] for k in range(3)])
            ur = rm.Pose_2_UR(pose)
            ref = [ur[0] / 1000.0, ur[1] / 1000.0, ur[2] / 1000.0, ur[3], ur[4], ur[5]]
            dp = math.sqrt(sum((g[k] - ref[k]) ** 2 for k in range(3)))
            if dp > 1e-5:
                failures.append(f"{example} #{i}: position {g[:3]} vs robodk {ref[:3]}")
            dv = max(abs(g[k] - ref[k]) for k in range(3, 6))
            if dv > 1e-5:
                angle = math.sqrt(sum(c * c for c in g[3:]))
                same = rotation_angle_between(g[3:], ref[3:]) < math.radians(0.001)
                if same and abs(angle - math.pi) < 1e-5:
                    half_turn_sign += 1
                else:
                    failures.append(f"{example} #{i}: rotation vector {g[3:]} vs robodk {ref[3:]}")
            checked += 1
    print(f"{checked} poses checked against robodk.robomath.Pose_2_UR; "
          f"{half_turn_sign} half turns where robodk picks the other (equivalent) sign")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures or checked == 0 else 0)


if __name__ == "__main__":
    main()
