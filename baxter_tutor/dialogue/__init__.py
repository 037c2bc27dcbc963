"""The expert dialogue: a headless state machine and the semantic hierarchy it builds.

:class:`ExpertDialogue` (machine.py) plays each learned segment, reads the expert's answers
(answers.py) and emits effects (effects.py) for a front end to carry out, speaking only the
phrases of phrases.py; it grows a :class:`SemanticHierarchy` (hierarchy.py, checked against
the schema of hierarchy_schema.py), the paper's Figure 1 tree, which hierarchy_views.py draws
and exports. Known motions are recognised by matching.py; kept pieces are joined by motion.py.
No I/O, no UI. See docs/dialogue.md.
"""

from baxter_tutor.dialogue.answers import normalize_label, parse_answer
from baxter_tutor.dialogue.effects import (
    Ask,
    Effect,
    Finished,
    Note,
    Play,
    RequestDemonstration,
    ReturnTo,
    Save,
    Say,
)
from baxter_tutor.dialogue.hierarchy import SCHEMA_VERSION, SemanticHierarchy
from baxter_tutor.dialogue.machine import (
    DEFAULT_STILL_THRESHOLD,
    Confirmation,
    DialogueError,
    ExpertDialogue,
)
from baxter_tutor.dialogue.phrases import Q_CORRECT, Q_DEMO, Q_NAME, SAY_KNOWN, SAY_NEW

__all__ = [
    "DEFAULT_STILL_THRESHOLD",
    "Q_CORRECT",
    "Q_DEMO",
    "Q_NAME",
    "SAY_KNOWN",
    "SAY_NEW",
    "SCHEMA_VERSION",
    "Ask",
    "Confirmation",
    "DialogueError",
    "Effect",
    "ExpertDialogue",
    "Finished",
    "Note",
    "Play",
    "RequestDemonstration",
    "ReturnTo",
    "Save",
    "Say",
    "SemanticHierarchy",
    "normalize_label",
    "parse_answer",
]
