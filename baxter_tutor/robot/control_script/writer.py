"""Writing a control script: the text that parses back to the same script."""

from __future__ import annotations

from collections import Counter

import numpy as np

from baxter_tutor.robot.control_script.model import DEFAULT_RATE, ControlScript, Wait
from baxter_tutor.robot.joints import POSES

__all__ = ["format_control_script"]


def format_control_script(script: ControlScript) -> str:
    """The text of ``script``; ``parse_control_script(format_control_script(s)) == s``.

    Comments other than labels are not kept. The most common speed becomes the ``rate`` line
    and joints at that speed are written bare (``s1-``); others carry their speed (``e1+0.3``).
    """
    out = [f"arm {script.arm}"]
    pose = next(
        (name for name, p in POSES.items() if np.array_equal(p[script.arm], script.start)), None
    )
    out.append(
        f"start {pose}" if pose else "start " + " ".join(repr(float(x)) for x in script.start)
    )
    mags = Counter(abs(r) for s in script.inputs for r in s.rates.values())
    rate = mags.most_common(1)[0][0] if mags else DEFAULT_RATE
    out.append(f"rate {rate!r}")
    part: str | None = None
    for step in script.steps:
        if isinstance(step, Wait):
            out.append(f"wait {float(step.duration)!r}s")
            continue
        if step.part != part:
            if step.part is None or not step.part.strip() or "#" in step.part or "\n" in step.part:
                raise ValueError(f"part {step.part!r} cannot be written in a control script")
            out.append(f"part {step.part}")
            part = step.part
        toks = []
        for name, r in step.rates.items():
            sign = "+" if r > 0 else "-"
            toks.append(f"{name}{sign}" if abs(r) == rate else f"{name}{sign}{abs(float(r))!r}")
        text = " ".join(toks) + f" {float(step.duration)!r}s"
        if step.label:
            if "\n" in step.label or "\r" in step.label:
                raise ValueError(f"label {step.label!r} spans lines")
            text += f"  # {step.label}"
        out.append(text)
    out.append("")
    return "\n".join(out)
