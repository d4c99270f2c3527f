"""The status codes every kernel returns, one vocabulary (the compiled core's ``STATUS_*``).

Finished; stopped at its label (or state) limit; stopped on cycles the caller makes
elementary (the reliability fronts); stopped before its stages settled (the adaptive search).
"""

__all__ = ["STATUS_DONE", "STATUS_LIMIT", "STATUS_CYCLES", "STATUS_UNSETTLED"]

STATUS_DONE = 0
STATUS_LIMIT = 1
STATUS_CYCLES = 2
STATUS_UNSETTLED = 3
