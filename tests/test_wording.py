"""Issue 14's small things in the words the program prints: counts agree with their nouns,
joint instructions are instructions, each command's help lists its own options, and the
README says how `tree --png` is called."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from baxter_tutor.cli import main
from baxter_tutor.common.text import plural
from baxter_tutor.dialogue.phrases import summary
from baxter_tutor.tutoring.phrases import joint_cue

REPO = Path(__file__).resolve().parent.parent


def test_counts_agree_with_their_nouns():
    assert plural(1, "input") == "1 input" and plural(2, "input") == "2 inputs"
    assert plural(0, "session") == "0 sessions"
    assert plural(1, "unique class", "unique classes") == "1 unique class"
    assert plural(3, "unique class", "unique classes") == "3 unique classes"
    one = summary(1, 1, 0, 0, 0, 0)
    assert one.startswith("1 subtask kept") and "1 subtasks" not in one


def test_joint_instructions_read_as_instructions():
    """ "Move e1 bends, w0 rolls cw." was the old control cue: a verb after a verb."""
    assert joint_cue("e1 bends, w0 rolls cw") == "Bend e1 and roll w0 cw"
    assert joint_cue("s1 down") == "Move s1 down"
    assert joint_cue("hold still") == "Hold still"


def test_retention_help_lists_its_own_options_only():
    out = CliRunner().invoke(main, ["retention", "--help"]).output
    for novice_only in ("--from", "--participant", "--condition", "--proficiency", "--strategy"):
        assert novice_only not in out, novice_only
    assert "--day1" in out and "--min-gap-days" in out


def test_readme_and_help_agree_that_tree_png_takes_a_file():
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert "tree SESSION [--png OUT.png]" in readme
    out = CliRunner().invoke(main, ["tree", "--help"]).output
    assert "--png" in out and "FILE" in out
