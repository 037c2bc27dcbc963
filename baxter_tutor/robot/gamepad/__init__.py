"""Gamepad and keyboard teleoperation.

:mod:`.mapping` (input state -> velocity command) and :mod:`.recorder` are pure and import no
pygame, so this package's top level does not either; the pygame device lives in
:mod:`.pygame_pad` and the SDL virtual joystick used by the tests in :mod:`.virtual`.
"""

from baxter_tutor.robot.gamepad.mapping import (
    CONTROLLERS,
    KeyboardMapper,
    MappingConfig,
    TeleopCommand,
    TeleopMapper,
    detect_controller,
    load_mapping,
    mapping_from_dict,
)
from baxter_tutor.robot.gamepad.recorder import TeleopRecorder

__all__ = [
    "CONTROLLERS",
    "KeyboardMapper",
    "MappingConfig",
    "TeleopCommand",
    "TeleopMapper",
    "TeleopRecorder",
    "detect_controller",
    "load_mapping",
    "mapping_from_dict",
]
