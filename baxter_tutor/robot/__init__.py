"""The robot layer: joints, trajectories, the SDK CSV, control scripts, teleoperation, ports.

The core modules here import nothing above :mod:`baxter_tutor.common`. The two device
backends, :mod:`baxter_tutor.robot.sim` (PyBullet) and :mod:`baxter_tutor.robot.gamepad`
(pygame; its mapping and recorder are pure), implement the Protocols of
:mod:`baxter_tutor.robot.ports`; only the front ends import them.
"""
