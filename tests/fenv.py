"""The CPU rounding mode, set with the C library's fesetround (for tests).

Another library in the process (codac, pyibex) may leave the CPU rounding
upward; the interval code must stay outward in every mode.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import platform

LIBM = ctypes.CDLL(ctypes.util.find_library("m") or None)
# <fenv.h> values on x86-64 and aarch64 glibc
MODES = (
    {"nearest": 0x000, "down": 0x400, "up": 0x800, "zero": 0xC00}
    if platform.machine() in ("x86_64", "AMD64")
    else {"nearest": 0x000, "up": 0x400000, "down": 0x800000, "zero": 0xC00000}
)
