"""Where the Baxter URDF lives, in a source checkout and in an installed wheel."""

from __future__ import annotations

from pathlib import Path

from baxter_tutor.common.errors import BaxterTutorError

_PACKAGE = Path(__file__).resolve().parents[2]

#: Places tried in order: the wheel copy (pyproject force-includes ``urdf/`` as
#: ``baxter_tutor/_urdf/``), then the repository's ``urdf/`` next to the package.
CANDIDATES: tuple[Path, ...] = (
    _PACKAGE / "_urdf" / "baxter.urdf",
    _PACKAGE.parent / "urdf" / "baxter.urdf",
)


def default_urdf_path() -> Path:
    """Path of ``baxter.urdf`` for this installation.

    Works in an editable checkout (``<repo>/urdf/baxter.urdf``) and in an installed wheel
    (``baxter_tutor/_urdf/baxter.urdf``), so callers never hard-code either layout.
    """
    for path in CANDIDATES:
        if path.is_file():
            return path
    tried = ", ".join(str(p) for p in CANDIDATES)
    raise BaxterTutorError(
        f"the Baxter model baxter.urdf is missing (looked in {tried})",
        hint="reinstall baxter-tutor; the wheel ships it as baxter_tutor/_urdf/baxter.urdf",
    )
