"""normlab's version, written into every file normlab makes (sessions, studies, sweeps)."""

__version__ = "0.1.0"
