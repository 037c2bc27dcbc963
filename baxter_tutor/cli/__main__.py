"""``python -m baxter_tutor.cli`` is ``baxter-tutor``."""

from baxter_tutor.cli import main

main()
