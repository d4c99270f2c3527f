"""The version of uavplan (a module of its own, so reading it imports nothing else)."""

__version__ = "0.2.0"
