"""Where eostool keeps downloaded tables, and how every subcommand finds a material's table there.

The data directory is, in order: an explicit ``directory`` argument (``--dir``), the environment
variable ``EOSTOOL_DATA_DIR``, or the user's data directory for eostool
(:func:`eostool.userdirs.user_data_dir`).
"""

from __future__ import annotations

import os
from pathlib import Path

from eostool.materials import MaterialInfo

ENV_DATA_DIR = "EOSTOOL_DATA_DIR"


def data_dir(directory: str | Path | None = None) -> Path:
    """The directory that holds fetched tables (it need not exist yet)."""
    if directory is not None:
        return Path(directory).expanduser()
    env = os.environ.get(ENV_DATA_DIR)
    if env:
        return Path(env).expanduser()
    from eostool.userdirs import user_data_dir

    return user_data_dir()


def find_file(file_name: str, directory: str | Path | None = None) -> Path | None:
    """The path of the table file ``file_name`` in the data directory (plain or ``.gz``), or None."""
    base = data_dir(directory)
    for candidate in (base / file_name, base / (file_name + ".gz")):
        if candidate.is_file():
            return candidate
    return None


def find_table(info: MaterialInfo, directory: str | Path | None = None) -> Path | None:
    """The path of ``info``'s table in the data directory (plain or ``.gz``), or None if absent."""
    return None if info.table_file is None else find_file(info.table_file, directory)
