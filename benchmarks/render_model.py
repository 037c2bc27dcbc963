"""Render the pictures of the Baxter model used in docs/baxter-model.md (not run by CI).

Usage: python benchmarks/render_model.py [OUT_DIR]   (default docs/img)
"""

from __future__ import annotations

import sys
from pathlib import Path

from baxter_tutor.robot.joints import POSES
from baxter_tutor.robot.sim import PyBulletArm, save_png, save_strip


def main(out_dir: Path) -> None:
    with PyBulletArm("left") as arm:
        save_png(out_dir / "baxter-untuck.png", arm.render(320, 240, camera="full"))
        save_png(out_dir / "baxter-untuck-front.png", arm.render(320, 240, camera="front"))
        frames = []
        for pose in ("zero", "neutral", "untuck", "tuck"):
            arm.set_positions(POSES[pose]["left"])
            arm.set_other_arm(POSES[pose]["right"])
            frames.append(arm.render(200, 150, camera="front"))
        save_strip(out_dir / "baxter-poses.png", frames, columns=4)
    for png in sorted(out_dir.glob("baxter-*.png")):
        print(f"{png}  {png.stat().st_size / 1024:.0f} KB")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/img"))
