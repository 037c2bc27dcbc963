"""Questions per expert session: the bundled demonstrations and the real recordings.

Run: ``.venv/bin/python benchmarks/bench_questions.py [--write]``

Each row is a real expert session (``session.expert.ExpertSession``: learning, the segments
the dialogue receives, the dialogue itself), counting how often the robot asks "Is the
motion correct?" and how many questions it asks in all:

* the bundled "Hello, please" (its gold has 9 inputs; target 9-11) answered by the
  simulated expert, through the command line exactly as a user runs it
  (``baxter-tutor expert --oracle --no-sim``), and answered "yes" plus a name every time;
* every real recording, from four jittered copies of it (``synthetic.perturb``: noise 0.002
  rad, +-5 % time warp) as the demonstrations of its moving arm (the left one when both
  move), answered "yes" plus a name every time;
* the real oscillation (target at most 8): the shoulder-yaw sweeps of
  ``shibatalab_calibration_motion1_left`` between 3.0 and 10.1 s (there is no real
  goodbye wave in the shared data; ``tests/real_recordings.py``).

``--write`` puts the table into docs/learning.md (``bench:questions``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

from learning_sets import REPO, need_real, real, replace_block, table

Q_CORRECT = "Is the motion correct?"


def answer_yes(demos, arm: str, root: Path, name: str) -> tuple[int, int, int]:
    """(segments, "Is the motion correct?" asked, questions in all) answering yes + a name."""
    from baxter_tutor.dialogue.phrases import Q_NAME
    from baxter_tutor.session.expert import ExpertSession

    session = ExpertSession.create(name, demos, arm=arm, root=root)
    with session:
        session.start()
        correct = total = k = 0
        while not session.finished:
            ask = session.pending
            total += 1
            if ask.question == Q_CORRECT:
                correct += 1
                session.feed_answer("yes")
            elif ask.question == Q_NAME:
                k += 1
                session.feed_answer(f"motion {k}")
            else:
                session.feed_answer("unimportant")
        n_segments = len(session.dialogue.segments)
    return n_segments, correct, total


def oracle_cli(root: Path) -> tuple[int, int]:
    """("Is the motion correct?" asked, questions in all) of ``expert --oracle --no-sim``."""
    exe = Path(sys.executable).with_name("baxter-tutor")
    out = subprocess.run(
        [
            str(exe),
            "expert",
            "--oracle",
            "--no-sim",
            "--jsonl",
            "--sessions-dir",
            str(root),
            "--session",
            "oracle",
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    asks = [json.loads(line) for line in out.splitlines() if line.startswith('{"kind": "ask"')]
    return sum(a["question"] == Q_CORRECT for a in asks), len(asks)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    from baxter_tutor.data import default_demos
    from baxter_tutor.learning.synthetic import perturb

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        c, t = oracle_cli(root / "cli")
        rows.append(
            ["bundled Hello, please: simulated expert (`expert --oracle`)", "", str(c), str(t)]
        )
        n, c, t = answer_yes(list(default_demos()), "left", root, "bundled")
        rows.append(["bundled Hello, please: yes + a name", str(n), str(c), str(t)])
        need_real()
        wave = real.load(real.WAVE).slice(*real.WAVE_SPAN)
        n, c, t = answer_yes([perturb(wave, s)[0] for s in range(4)], "left", root, "wave")
        lo, hi = real.WAVE_SPAN
        rows.append(
            [
                f"real oscillation ({real.WAVE.removesuffix('.csv')} {lo}-{hi} s)",
                str(n),
                str(c),
                str(t),
            ]
        )
        print(rows[-1], flush=True)
        for name in real.names():
            arm = real.labels(name)["arm"]
            arm = "left" if arm == "both" else arm
            traj = real.load(name)
            n, c, t = answer_yes(
                [perturb(traj, s)[0] for s in range(4)], arm, root, name.removesuffix(".csv")
            )
            rows.append([f"{name.removesuffix('.csv')} ({arm} arm)", str(n), str(c), str(t)])
            print(rows[-1], flush=True)
    text = (
        "Measured with `.venv/bin/python benchmarks/bench_questions.py --write` (Python "
        f"{platform.python_version()}, {os.cpu_count()} cores, 1-min load average {load:.1f} at "
        "the start; the counts do not depend on the machine).\n\n"
    ) + table(["session", "segments", '"Is the motion correct?"', "questions in all"], rows)
    print(text)
    if args.write:
        replace_block(REPO / "docs" / "learning.md", "questions", text)


if __name__ == "__main__":
    os.environ.setdefault("BAXTER_TUTOR_SESSIONS", tempfile.mkdtemp())
    main()
