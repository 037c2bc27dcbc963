"""Apply each code mutation that once survived the whole suite (issue 15) and run the tests
that must catch it; prints one line per mutation and exits 1 if any survives.

Run from the repository root: ``.venv/bin/python .ci/mutations.py``. Each file is restored
afterwards, whatever happens.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

MUTATIONS = [
    (
        "a yes-parser that takes any answer starting with its letter ('yank up' is yes)",
        "baxter_tutor/dialogue/answers.py",
        "    return COMMANDS.get(normalize_label(text))\n",
        "    key = normalize_label(text)\n"
        "    return next((v for k, v in COMMANDS.items() if key.startswith(k[0])), None)\n",
        [
            "tests/test_dialogue_machine.py::test_only_exact_one_word_answers_are_commands",
            "tests/test_transcripts.py",
        ],
    ),
    (
        "journal append without fsync",
        "baxter_tutor/session/journal.py",
        "            write_all(fd, line)\n            os.fsync(fd)\n",
        "            write_all(fd, line)\n",
        ["tests/test_crash_writes.py::test_journal_append_is_one_write_then_fsync"],
    ),
    (
        "atomic write without the directory fsync",
        "baxter_tutor/common/files.py",
        "    try:\n        fsync_dir(target.parent)\n    except OSError as exc:\n"
        "        raise write_error(target, exc) from exc\n    return target\n",
        "    return target\n",
        [
            "tests/test_crash_writes.py::test_atomic_write_is_write_fsync_rename_fsync_folder",
            "tests/test_crash_writes.py::test_every_writer_goes_through_the_atomic_helper",
        ],
    ),
    (
        "outlier ratio whose median includes the demonstration itself",
        "baxter_tutor/learning/pipeline.py",
        "        others = np.delete(dists, k)\n",
        "        others = dists\n",
        [
            "tests/test_pipeline.py::test_outlier_ratio_is_the_distance_over_the_median_of_the_others",
            "tests/test_pipeline.py::test_outlier_demonstration_is_named_and_can_be_excluded",
        ],
    ),
    (
        "lock takeover without the same-file recheck",
        "baxter_tutor/session/lock.py",
        "            if not _same_file(old, self.path):\n"
        "                return False  # replaced or removed while we looked: start over\n",
        "",
        ["tests/test_lock.py::test_takeover_rechecks_that_the_stale_file_is_still_the_lock"],
    ),
]


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    survived = 0
    for name, rel, old, new, tests in MUTATIONS:
        path = root / rel
        source = path.read_text()
        if source.count(old) != 1:
            print(f"{name}: the code to mutate is not in {rel} (update this script)")
            survived += 1
            continue
        path.write_text(source.replace(old, new))
        try:
            run = subprocess.run(
                [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests],
                capture_output=True,
                text=True,
                cwd=root,
            )
        finally:
            path.write_text(source)
        failed = [ln.split(" - ")[0] for ln in run.stdout.splitlines() if ln.startswith("FAILED")]
        caught = run.returncode != 0 and bool(failed)
        survived += not caught
        print(f"{'caught' if caught else 'SURVIVED'}: {name}: {len(failed)} failed: {failed}")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
