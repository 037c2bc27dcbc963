"""baxter_tutor: a simulated Baxter that learns a motion from an expert and teaches novices.

Each sub-package is a layer and imports only the layers below it (docs/architecture.md,
checked by tests/test_layers.py): common, robot, data, learning, dialogue, tutoring, session,
study, then the front ends transcript, tui and cli. The headless core never imports textual,
pygame, pybullet or click; the device backends are :mod:`baxter_tutor.robot.sim` and
:mod:`baxter_tutor.robot.gamepad`.
"""

__version__ = "0.1.0"
