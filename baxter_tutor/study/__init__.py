"""The robot as tutor: scoring novices, the study statistics, plots and simulated novices.

Everything here is domain core (no textual, pygame, pybullet or click). ``plots`` imports
matplotlib lazily, inside its functions, with the Agg backend.
"""
