"""Sessions on disk: atomic files, the event journal, the lock, session folders.

Everything public is re-exported from :mod:`baxter_tutor.session.store`; see docs/sessions.md.
This package is part of the headless core: no UI, no simulator.
"""

from baxter_tutor.session.store import *  # noqa: F403
from baxter_tutor.session.store import __all__  # noqa: F401
