"""A flight check: a mission flown in a flight-dynamics model, and the route's checks on the flown track.

:func:`fly_path` (:mod:`.aircraft`) flies a mission's polyline in JSBSim with the guidance law
of :mod:`.guidance`; :func:`check_flight` (:mod:`.check`) re-evaluates the route on the track.
JSBSim is optional (``pip install "uavplan[sim]"``); the guidance and the check need only numpy.
"""

from .aircraft import TURBULENCE, FlightSettings, FlownTrack, fly_path, require_jsbsim
from .check import FlightCheck, PointPass, check_flight
from .guidance import GuidanceCommand, GuidanceLaw, PathFollower

__all__ = ["GuidanceLaw", "GuidanceCommand", "PathFollower", "FlightSettings", "FlownTrack", "fly_path",
           "require_jsbsim", "TURBULENCE", "FlightCheck", "PointPass", "check_flight"]
