"""The stdin/stdout front end: a session driven by one answer per line (docs/transcripts.md)."""
