"""The one place where degrees meet radians.

Inside the code every angle is in radians; degrees appear only at the user's
edge (command-line flags, robot files, report labels) and pass through here.
"""

import numpy as np


def from_degrees(value):
    """Degrees (user input) to radians (internal)."""
    return np.deg2rad(value)


def angle_from_degrees(value):
    """A direction or rotation in degrees (user input) to radians, reduced exactly modulo 360 deg first.

    ``math.fmod`` (and ``np.fmod``) is exact, so 1e300 deg is the rotation it names
    (the double 1e300 is a multiple of 360: no rotation at all), not whatever a rounded
    1e300 * pi / 180 turns into.  Values inside (-360, 360) pass unchanged.
    """
    return np.deg2rad(np.fmod(np.asarray(value, dtype=float), 360.0))


def reduced_degrees(value):
    """An angle in degrees reduced exactly into (-360, 360) (its sign kept): what :func:`angle_from_degrees` uses."""
    return np.fmod(np.asarray(value, dtype=float), 360.0)


def to_degrees(value):
    """Radians (internal) to degrees (display)."""
    return np.rad2deg(value)


def display_degrees(value):
    """Radians (internal) to degrees rounded to 1e-9 deg, so that 15 deg reads 15, not 14.999999999999998."""
    return np.round(np.rad2deg(value), 9)


#: Arc-seconds in a radian: actuator errors are stated in arcsec at the user's edge.
ARCSEC_PER_RAD = 180.0 * 3600.0 / np.pi


def from_arcsec(value):
    """Arc-seconds (user input) to radians (internal)."""
    return np.asarray(value, dtype=float) / ARCSEC_PER_RAD


def to_arcsec(value):
    """Radians (internal) to arc-seconds (display)."""
    return np.asarray(value, dtype=float) * ARCSEC_PER_RAD


def arcsec_words(error_rad) -> str:
    """Actuator error bounds [rad] in words: "7 arcsec" for one bound, "7, 7, 7, 70 arcsec (joints 1 to 4)".

    Three significant digits, never rounded to 0: 1e-9 arcsec reads "1e-09 arcsec".
    """
    vals = [float(f"{v:.3g}") for v in to_arcsec(np.atleast_1d(error_rad))]
    if len(set(vals)) == 1:
        return f"{vals[0]:g} arcsec"
    return f"{', '.join(f'{v:g}' for v in vals)} arcsec (joints 1 to {len(vals)})"


#: Millimetres in a metre: the tool's speeds are stated in m/s and torques in N m at the user's edge, the model
#: computing in mm (mm/s, N mm).
MM_PER_M = 1000.0


def to_m_per_s(mm_per_s):
    """mm/s (internal) to m/s (display)."""
    return np.asarray(mm_per_s, dtype=float) / MM_PER_M


def from_newton_metres(value):
    """N m (user input) to N mm (internal: a force in N times a length in mm)."""
    return np.asarray(value, dtype=float) * MM_PER_M


def to_newton_metres(value):
    """N mm (internal) to N m (display)."""
    return np.asarray(value, dtype=float) / MM_PER_M
