"""Repository contracts: CI runs the README's test command; the core stays headless; no pickle."""

from __future__ import annotations

import ast
import importlib.util
import json
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import baxter_tutor

REPO = Path(__file__).resolve().parent.parent
PKG = Path(baxter_tutor.__file__).parent

#: The front ends and device backends: the packages and modules allowed to import UI, device
#: or simulator libraries (tests/test_layers.py checks the same rule on the source).
FRONT_ENDS = (
    "baxter_tutor.robot.sim",
    "baxter_tutor.robot.gamepad.pygame_pad",
    "baxter_tutor.robot.gamepad.virtual",
    "baxter_tutor.transcript",
    "baxter_tutor.tui",
    "baxter_tutor.cli",
)
FORBIDDEN = ("textual", "pygame", "pybullet", "click")


def _readme_setup_lines() -> list[str]:
    text = (REPO / "README.md").read_text()
    first_screen = text.split("\n## ", 1)[0]
    return re.findall(r"^\s*(python3 -m venv .*)$", first_screen, flags=re.M)


def test_readme_first_screen_has_exactly_two_setup_commands():
    lines = _readme_setup_lines()
    assert len(lines) == 2, lines
    assert any("pytest" in line for line in lines)
    assert any("baxter-tutor" in line and "pytest" not in line for line in lines)


def test_ci_runs_the_readme_test_command():
    test_line = next(line for line in _readme_setup_lines() if "pytest" in line)
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    assert test_line.strip() in [c.strip() for c in ci], (test_line, ci)


def _core_modules() -> list[str]:
    names = []
    for info in pkgutil.walk_packages([str(PKG)], prefix="baxter_tutor."):
        if not info.name.startswith(FRONT_ENDS):
            names.append(info.name)
    for prefix in FRONT_ENDS:  # every entry names something that exists
        assert importlib.util.find_spec(prefix) is not None, prefix
    return names


def test_core_never_imports_ui_device_or_simulator_libraries():
    mods = _core_modules()
    assert "baxter_tutor.robot.trajectory" in mods and "baxter_tutor.robot.joints" in mods
    code = (
        "import importlib, json, sys\n"
        f"mods = {mods!r}\n"
        "for m in mods: importlib.import_module(m)\n"
        f"bad = sorted({{k.split('.')[0] for k in sys.modules}} & set({FORBIDDEN!r}))\n"
        "print(json.dumps(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []


def test_no_pickle_eval_or_exec_in_the_package():
    offenders = []
    for path in PKG.rglob("*.py"):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
                if any(n.split(".")[0] in ("pickle", "cPickle", "dill", "shelve") for n in names):
                    offenders.append(f"{path}:{node.lineno} imports pickle-like module")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                if node.func.id in ("eval", "exec"):
                    offenders.append(f"{path}:{node.lineno} calls {node.func.id}")
            if isinstance(node, ast.keyword) and node.arg == "allow_pickle":
                if not (isinstance(node.value, ast.Constant) and node.value.value is False):
                    offenders.append(f"{path}:{node.lineno} allow_pickle not False")
    assert offenders == []


def test_ruff_is_clean():
    out = subprocess.run(
        [sys.executable, "-m", "ruff", "check", str(PKG), str(REPO / "tests")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_is_clean(tmp_path):
    """mypy (pinned in the test extra, configured in pyproject.toml) reports no error; a fresh
    cache directory so that a stale cache can never hide one."""
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "mypy-cache")],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Success: no issues found" in out.stdout


def test_no_other_way_to_run_code_from_data_in_the_package():
    """Closes the gaps of the scan above (issue 7, "nothing executed from data"): eval/exec
    reached as attributes (``builtins.eval``), ``compile`` and ``__import__`` of text,
    marshal/joblib/jsonpickle/yaml imports, pandas ``read_pickle``, and every ``np.load`` call
    must say ``allow_pickle=False`` itself (not rely on numpy's default)."""
    code_modules = ("marshal", "joblib", "jsonpickle", "yaml", "torch", "cloudpickle")
    offenders = []
    for path in PKG.rglob("*.py"):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
                if any(n.split(".")[0] in code_modules for n in names):
                    offenders.append(f"{path}:{node.lineno} imports {names}")
            if not isinstance(node, ast.Call):
                continue
            func = node.func
            name = (
                func.id
                if isinstance(func, ast.Name)
                else (func.attr if isinstance(func, ast.Attribute) else "")
            )
            if name in ("eval", "exec", "compile", "__import__", "read_pickle", "loads") and (
                name != "loads" or _owner(func) in ("pickle", "marshal", "dill")
            ):
                if name == "compile" and _owner(func) == "re":
                    continue
                offenders.append(f"{path}:{node.lineno} calls {name}")
            if name == "load" and _owner(func) in ("np", "numpy"):
                ok = any(
                    k.arg == "allow_pickle"
                    and isinstance(k.value, ast.Constant)
                    and k.value.value is False
                    for k in node.keywords
                )
                if not ok:
                    offenders.append(f"{path}:{node.lineno} np.load without allow_pickle=False")
    assert offenders == []


def _owner(func: ast.expr) -> str:
    """``np`` for ``np.load``; ``""`` for a bare name."""
    if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
        return func.value.id
    return ""
