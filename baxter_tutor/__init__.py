"""baxter_tutor: a simulated Baxter that learns a motion from an expert and teaches novices.

The domain core (trajectory, joints, learning, dialogue, hierarchy, session, ports) is
headless: it never imports textual, pygame, pybullet or click. Front ends and device
backends live in :mod:`baxter_tutor.sim`, :mod:`baxter_tutor.gamepad`, :mod:`baxter_tutor.tui`
and :mod:`baxter_tutor.cli`.
"""

__version__ = "0.1.0"
