"""The Textual front end: :class:`BaxterTutorApp` and its screens.

Front end only: it may import textual, rich, the simulator and the gamepad package; the
core never imports it. The session core is reached through :mod:`baxter_tutor.tui.driver`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from baxter_tutor.tui.app import BaxterTutorApp

__all__ = ["BaxterTutorApp"]


def __getattr__(name: str) -> Any:
    if name == "BaxterTutorApp":
        from baxter_tutor.tui.app import BaxterTutorApp

        return BaxterTutorApp
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
