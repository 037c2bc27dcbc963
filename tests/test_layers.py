"""The package's layers, read from the source: every import goes down (docs/architecture.md).

The imports are read with :mod:`ast` from every module of the package, including the lazy
ones inside functions and those under ``if TYPE_CHECKING:``, so a back door through a local
import counts like any other. Nothing is imported to check it.

The rules:

- each folder of ``baxter_tutor/`` belongs to one layer (:data:`LAYERS`, lowest first) and
  imports only from its own folder and the layers below; folders that share a layer (the
  front ends) do not import each other;
- the device backends (:data:`BACKENDS`) are imported only by the front ends and by
  themselves, so the headless core runs without PyBullet or pygame;
- the UI and device libraries are each imported by one place only (:data:`LIBRARY_HOMES`).
"""

from __future__ import annotations

import ast
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

import baxter_tutor

PKG = Path(baxter_tutor.__file__).resolve().parent

#: Lowest first. A folder imports only its own modules and those of earlier layers.
LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"common"}),
    frozenset({"robot"}),
    frozenset({"data"}),
    frozenset({"learning"}),
    frozenset({"dialogue"}),
    frozenset({"tutoring"}),
    frozenset({"session"}),
    frozenset({"study"}),
    frozenset({"transcript", "tui"}),
    frozenset({"cli"}),
)
FRONT_ENDS = frozenset({"transcript", "tui", "cli"})
#: Modules (and packages, with everything under them) that drive real devices.
BACKENDS = (
    "baxter_tutor.robot.sim",
    "baxter_tutor.robot.gamepad.pygame_pad",
    "baxter_tutor.robot.gamepad.virtual",
)
#: Third-party library -> the only module prefixes allowed to import it.
LIBRARY_HOMES = {
    "pybullet": ("baxter_tutor.robot.sim",),
    "pygame": ("baxter_tutor.robot.gamepad.pygame_pad", "baxter_tutor.robot.gamepad.virtual"),
    "textual": ("baxter_tutor.tui",),
    "click": ("baxter_tutor.cli",),
    # sklearn.base alone loads scipy.stats and pandas: the commands' path must not meet it
    "sklearn": ("baxter_tutor.learning.estimators",),
}


@dataclass(frozen=True)
class Import:
    module: str  #: the importing module
    target: str  #: the imported module, resolved (``from a import b`` -> ``a.b`` if b is one)
    line: int


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(dotted: str, root: Path) -> bool:
    rel = Path(*dotted.split(".")[1:]) if "." in dotted else Path()
    base = root / rel
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def read_imports(root: Path) -> list[Import]:
    """Every import statement of every module under ``root`` (a copy of the package)."""
    out: list[Import] = []
    for path in sorted(root.rglob("*.py")):
        mod = module_name(path, root)
        is_pkg = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    out.append(Import(mod, alias.name, node.lineno))
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    base = base[: len(base) - (node.level - 1)]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    if source.startswith("baxter_tutor") and _is_module(sub, root):
                        out.append(Import(mod, sub, node.lineno))
                    else:
                        out.append(Import(mod, source, node.lineno))
    return out


def folder(dotted: str) -> str | None:
    """The top folder of a package module (``baxter_tutor.robot.sim.urdf`` -> ``robot``)."""
    parts = dotted.split(".")
    if parts[0] != "baxter_tutor" or len(parts) < 2:
        return None
    return parts[1]


def layer_of(name: str) -> int:
    for i, group in enumerate(LAYERS):
        if name in group:
            return i
    raise KeyError(name)


def _under(dotted: str, prefix: str) -> bool:
    return dotted == prefix or dotted.startswith(prefix + ".")


def violations(root: Path) -> list[str]:
    """Each broken rule as ``module:line imports target (why)``; empty when all hold."""
    bad: list[str] = []
    folders = {p.name for p in root.iterdir() if (p / "__init__.py").is_file()}
    unknown = folders - set().union(*LAYERS)
    bad += [f"folder baxter_tutor/{f}/ is in no layer of tests/test_layers.py" for f in unknown]
    for imp in read_imports(root):
        where = f"{imp.module}:{imp.line} imports {imp.target}"
        src, dst = folder(imp.module), folder(imp.target)
        top = imp.target.split(".")[0]
        if top in LIBRARY_HOMES and not any(
            _under(imp.module, home) for home in LIBRARY_HOMES[top]
        ):
            bad.append(f"{where} (only {', '.join(LIBRARY_HOMES[top])} may import {top})")
        if top != "baxter_tutor":
            continue
        if dst is None:  # the root package: only __version__ lives there
            continue
        if src is None:
            bad.append(f"{where} (the root package imports nothing)")
            continue
        if src in unknown or dst in unknown:
            continue
        if src != dst:
            ls, ld = layer_of(src), layer_of(dst)
            if ld > ls:
                bad.append(f"{where} (upward: {src} is below {dst})")
            elif ld == ls:
                bad.append(f"{where} ({src} and {dst} share a layer and stay apart)")
        backend = next((b for b in BACKENDS if _under(imp.target, b)), None)
        if backend and src not in FRONT_ENDS and not any(_under(imp.module, b) for b in BACKENDS):
            bad.append(f"{where} (a device backend; only the front ends import it)")
    return bad


def test_every_import_goes_down() -> None:
    assert violations(PKG) == []


def test_reader_sees_lazy_and_type_checking_imports() -> None:
    imports = read_imports(PKG)
    # data/__init__.py reads the CSVs with a lazy import inside a function
    assert any(
        i.module == "baxter_tutor.data" and i.target == "baxter_tutor.robot.sdk_csv"
        for i in imports
    )
    assert len({i.module for i in imports}) > 60


@pytest.mark.parametrize(
    ("victim", "planted", "why"),
    [
        ("learning/dtw.py", "    from baxter_tutor.cli import main\n", "upward"),
        ("robot/joints.py", "    from baxter_tutor import data\n", "upward"),
        ("session/lock.py", "    import baxter_tutor.robot.sim.pybullet_arm\n", "device backend"),
        ("tui/home.py", "    from baxter_tutor.transcript import runner\n", "share a layer"),
        ("dialogue/machine.py", "    import textual\n", "may import textual"),
        (
            "learning/primitives.py",
            "    from sklearn.base import BaseEstimator\n",
            "may import sklearn",
        ),
    ],
)
def test_a_planted_import_is_caught(tmp_path: Path, victim: str, planted: str, why: str) -> None:
    """The check fails on a copy of the package with one bad lazy import added."""
    copy = tmp_path / "baxter_tutor"
    shutil.copytree(PKG, copy, ignore=shutil.ignore_patterns("__pycache__", "*.csv", "_urdf"))
    path = copy / victim
    path.write_text(
        path.read_text(encoding="utf-8") + "\n\ndef _planted():\n" + planted, encoding="utf-8"
    )
    found = violations(copy)
    assert len(found) == 1 and why in found[0], found


def test_architecture_doc_names_every_folder_and_module():
    """docs/architecture.md is the newcomer's map: every layer folder and every module of the
    package is named there in backticks, so a new module cannot land unexplained."""
    doc = (PKG.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    missing = []
    for folder in sorted({name for layer in LAYERS for name in layer}):
        if f"`{folder}/" not in doc:
            missing.append(f"{folder}/")
    for path in sorted(PKG.rglob("*.py")):
        stem = path.stem if path.stem != "__init__" else path.parent.name
        if path.parent == PKG or stem in ("__main__",):
            continue
        if f"`{stem}`" not in doc and f"`{stem}/" not in doc and f"{stem}/`" not in doc:
            missing.append(str(path.relative_to(PKG)))
    assert not missing, f"not in docs/architecture.md: {missing}"
