"""What the first ``learn`` in a fresh process pays for imports, and what scikit-learn's
``BaseEstimator`` would add to it were the commands' estimators to subclass it (those that
do, for scikit-learn's tools, live in ``learning/estimators.py``, off the commands' path).

Run: ``.venv/bin/python benchmarks/bench_imports.py [--repeats 7] [--write]`` (``--write``
replaces the ``bench:imports`` section of docs/performance.md).

Every row is a fresh interpreter, medians of ``--repeats`` (after one warm-up run that writes
the byte code). ``import sklearn.base`` imports ``scipy.stats`` unconditionally and pandas
whenever it is installed (``sklearn/utils/fixes.py``: ``try: import pandas``); pandas is
installed because statsmodels requires it, and statsmodels is required both by the study's
ANCOVA (``study/stats.py``) and by tslearn (the benchmarks' baseline, a runtime dependency
today). "pandas hidden" runs the same with an import hook that makes ``import pandas`` fail,
which is what scikit-learn sees when pandas is not installed. "first learn" reads the 4
bundled CSVs and runs ``learn_motion``; "+ BaseEstimator" imports ``sklearn.base`` first,
which is what the first learn would cost if an estimator on its path subclassed
``BaseEstimator``.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_tutor.data import default_demo_paths  # noqa: E402
from benchmarks._report import (  # noqa: E402
    REPO,
    arguments,
    fresh_env,
    machine,
    measured,
    write_section,
)

HIDE_PANDAS = (  # pandas as if not installed: its import fails, it is not in sys.modules
    "import sys, importlib.abc\n"
    "class NoPandas(importlib.abc.MetaPathFinder):\n"
    "    def find_spec(self, name, path, target=None):\n"
    "        if name.split('.')[0] == 'pandas':\n"
    "            raise ModuleNotFoundError(name)\n"
    "sys.meta_path.insert(0, NoPandas())\n"
)
LEARN = (
    "import sys; from baxter_tutor.robot.sdk_csv import read_sdk_csv; "
    "from baxter_tutor.learning.pipeline import learn_motion; "
    "learn_motion([read_sdk_csv(p) for p in sys.argv[1:]])"
)
CASES = (
    ("`python -c pass` (the interpreter)", "pass"),
    ("`import numpy`", "import numpy"),
    ("`import scipy.stats`", "import scipy.stats"),
    ("`import pandas`", "import pandas"),
    ("`import statsmodels.api`", "import statsmodels.api"),
    ("`import sklearn.base`", "import sklearn.base"),
    ("`import sklearn.base`, pandas hidden", HIDE_PANDAS + "import sklearn.base"),
    (
        "`import sklearn.base`, pandas hidden: is pandas loaded?",
        HIDE_PANDAS + "import sklearn.base; import sys; assert 'pandas' not in sys.modules",
    ),
    ("`from sklearn.cluster import KMeans`", "from sklearn.cluster import KMeans"),
    ("`import baxter_tutor.learning.pipeline`", "import baxter_tutor.learning.pipeline"),
    ("first learn (4 bundled CSVs)", LEARN),
    ("first learn + BaseEstimator", "import sklearn.base; " + LEARN),
    ("first learn + BaseEstimator, pandas hidden", HIDE_PANDAS + "import sklearn.base\n" + LEARN),
)


def run(code: str) -> float:
    demos = [str(p) for p in default_demo_paths()]
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, *demos], cwd=REPO, env=fresh_env(), check=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = arguments(__doc__, 7)
    args = ap.parse_args()
    at_start = machine()
    run(HIDE_PANDAS + "import sklearn.base, sys\nassert 'pandas' not in sys.modules")
    for _, code in CASES:
        run(code)
    times: dict[str, list[float]] = {name: [] for name, _ in CASES}
    for _ in range(args.repeats):  # interleaved, so load changes hit every row alike
        for name, code in CASES:
            times[name].append(run(code))
    med = {name: statistics.median(ts) for name, ts in times.items()}
    base = med[CASES[0][0]]
    rows = [
        f"| {name} | {med[name]:.3f} | {med[name] - base:+.3f} | "
        f"{min(times[name]):.3f} .. {max(times[name]):.3f} |"
        for name, _ in CASES
    ]
    first = med["first learn (4 bundled CSVs)"]
    with_be = med["first learn + BaseEstimator"]
    no_pandas = med["first learn + BaseEstimator, pandas hidden"]

    def verdict(v: float) -> str:
        return f"{v:.2f} s ({'under' if v < 1.0 else 'over'} the 1 s target)"

    text = (
        f"{measured(at_start)} "
        f"Wall seconds of a fresh process, medians of {args.repeats}.\n\n"
        "| process | median s | minus the bare interpreter | range |\n|---|---|---|---|\n"
        + "\n".join(rows)
        + "\n\n"
        f"The first learn as the code stands: {verdict(first)}; scikit-learn is not loaded "
        "(`learning/estimators.py`, the only module that imports it, is not on the path). "
        f"Were `BaseEstimator` on its path: {verdict(with_be)}; if pandas were not installed "
        "(statsmodels and tslearn "
        f"moved out of the runtime dependencies, e.g. to optional study and bench extras, or "
        f"the study's one OLS fit done with numpy): {verdict(no_pandas)}. `scipy.stats` is "
        "imported by "
        "`sklearn.base` whatever is installed, so it stays in every variant with "
        f"BaseEstimator: {med['`import scipy.stats`'] - base:.2f} s of its own here.\n"
    )
    print(text)
    if args.write:
        write_section("imports", "First call: imports and BaseEstimator", text)


if __name__ == "__main__":
    main()
