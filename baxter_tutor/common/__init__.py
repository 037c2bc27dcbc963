"""The bottom layer: the error hierarchy and exit codes, and safe file handling.

Everything else may import this package; it imports nothing else of baxter_tutor.
"""
