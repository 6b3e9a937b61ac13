"""Physical and GNSS constants, defined once (IS-GPS-200 values; gnss_lib_py keeps one such
module too). Every module imports them from here.

Examples
--------
>>> round(GPS_L1_WAVELENGTH, 6), SECONDS_PER_WEEK
(0.190294, 604800.0)
"""

__all__ = ["C_LIGHT", "GM_GPS", "GPS_L1_HZ", "GPS_L1_WAVELENGTH", "GPS_L2_HZ", "OMEGA_E",
           "SECONDS_PER_DAY", "SECONDS_PER_WEEK"]

C_LIGHT = 299_792_458.0
"""Speed of light in vacuum, m/s (IS-GPS-200)."""
GM_GPS = 3.986005e14
"""WGS-84 gravitational constant as IS-GPS-200 uses it, m^3/s^2."""
OMEGA_E = 7.2921151467e-5
"""WGS-84 Earth rotation rate, rad/s (IS-GPS-200)."""
GPS_L1_HZ = 1_575.42e6
"""GPS L1 carrier frequency, Hz."""
GPS_L2_HZ = 1_227.60e6
"""GPS L2 carrier frequency, Hz."""
GPS_L1_WAVELENGTH = C_LIGHT / GPS_L1_HZ
"""GPS L1 carrier wavelength, m."""
SECONDS_PER_DAY = 86_400
"""Seconds per day (GPS time has no leap seconds)."""
SECONDS_PER_WEEK = 604_800.0
"""Seconds per GPS week: continuous time is ``week * SECONDS_PER_WEEK + tow``."""
