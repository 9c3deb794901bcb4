"""The user's cache and data directories for eostool.

On Linux these follow the XDG base-directory rule as platformdirs applies it (``$XDG_CACHE_HOME`` or
``~/.cache``, ``$XDG_DATA_HOME`` or ``~/.local/share``, then ``eostool``; a variable that is unset,
empty or not an absolute path is ignored, as the XDG specification says), computed here because
importing platformdirs costs about 7 ms of a one-point query's start-up (its Unix module imports
``tempfile``); elsewhere (macOS, Windows) platformdirs decides.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

APP = "eostool"


def _xdg(variable: str, default: str) -> Path:
    value = os.environ.get(variable, "")
    return Path(value if os.path.isabs(value) else os.path.expanduser(default)) / APP


def user_cache_dir() -> Path:
    """The user's cache directory for eostool (it need not exist)."""
    if sys.platform.startswith("linux"):
        return _xdg("XDG_CACHE_HOME", "~/.cache")
    import platformdirs

    return Path(platformdirs.user_cache_dir(APP))


def user_data_dir() -> Path:
    """The user's data directory for eostool (it need not exist)."""
    if sys.platform.startswith("linux"):
        return _xdg("XDG_DATA_HOME", "~/.local/share")
    import platformdirs

    return Path(platformdirs.user_data_dir(APP, appauthor=False))
