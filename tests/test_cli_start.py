"""The command line imports a command's module only when that command runs.

``baxter_tutor.cli._COMMANDS`` names the module(s) of every command; these tests check it
against what the modules register, and that asking for one command imports nothing heavy
(the start-up times themselves are measured in benchmarks/bench_cli_start.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import click

from baxter_tutor import cli

REPO = Path(__file__).resolve().parent.parent


def test_the_command_table_lists_exactly_the_registered_commands():
    names = cli.main.list_commands(click.Context(cli.main))
    assert set(names) == set(cli._COMMANDS)
    assert set(cli.main.commands) == set(cli._COMMANDS)
    teaching = cli.main.get_command(click.Context(cli.main), "experiment")
    assert isinstance(teaching, click.Group)
    assert {"learning", "teaching"} <= set(teaching.commands)


PROBE = r"""
import json, sys
import click
from baxter_tutor.cli import main
before = set(sys.modules)
out = {}
for name in sys.argv[1:]:
    cmd = main.get_command(click.Context(main), name)
    out[name] = {
        "found": cmd is not None and cmd.name == name,
        "cli": sorted(m for m in sys.modules if m.startswith("baxter_tutor.cli.")),
        "heavy": sorted(
            m for m in ("numpy", "scipy", "sklearn", "pybullet", "textual", "rich", "pandas")
            if m in sys.modules
        ),
    }
print(json.dumps(out))
"""


def test_asking_for_a_command_imports_only_its_module_and_nothing_heavy():
    for names, module in ((["segment", "score", "learn"], "learn"), (["play"], "robot")):
        out = subprocess.run(
            [sys.executable, "-c", PROBE, *names],
            capture_output=True,
            text=True,
            check=True,
            cwd=REPO,
        )
        for name, seen in json.loads(out.stdout).items():
            assert seen["found"], name
            # its own module, and the shared option checks (light: click and the file helpers)
            assert seen["cli"] == sorted(
                [f"baxter_tutor.cli.{module}", "baxter_tutor.cli.options"]
            ), (
                name,
                seen,
            )
            assert seen["heavy"] == [], (name, seen)


def test_play_prints_no_pybullet_banner_on_either_stream():
    """pybullet prints "pybullet build time: ..." from C when imported; robot.sim silences it
    in the one place pybullet is imported, so `play` says only what it plays."""
    out = subprocess.run(
        [sys.executable, "-m", "baxter_tutor.cli", "play", "--speed", "50"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "build time" not in out.stdout + out.stderr
    assert out.stdout.startswith("played the gold standard (left arm, speed 50)")
    assert "playing the gold standard" in out.stderr


RUN = r"""
import json, sys
from baxter_tutor.cli import main
try:
    main(sys.argv[1:])
except SystemExit as stop:
    code = stop.code
heavy = ("sklearn", "scipy.stats", "pandas", "pybullet", "textual", "matplotlib")
print(json.dumps({"code": code, "loaded": [m for m in heavy if m in sys.modules]}))
"""


def test_learn_segment_and_score_run_without_loading_scikit_learn(tmp_path):
    """The commands that learn and segment use the estimators without ``BaseEstimator``
    (``learning/estimators.py`` is the only importer of scikit-learn): a whole run of each
    loads neither scikit-learn nor what it would bring (scipy.stats, pandas)."""
    from baxter_tutor.data import default_demo_paths

    demos = [str(p) for p in default_demo_paths()]
    runs = {
        "segment": ["segment", demos[0]],
        "score": ["score", demos[0]],
        "learn": ["learn", *demos, "-o", str(tmp_path / "L.csv")],
    }
    for name, argv in runs.items():
        out = subprocess.run(
            [sys.executable, "-c", RUN, *argv], capture_output=True, text=True, cwd=tmp_path
        )
        seen = json.loads(out.stdout.strip().splitlines()[-1])
        assert seen["code"] in (0, None), (name, out.stderr[-2000:])
        assert seen["loaded"] == [], (name, seen)
    assert (tmp_path / "L.csv").is_file()
