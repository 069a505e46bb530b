"""Where the project's files are: the config folder."""

from __future__ import annotations

import os
from pathlib import Path

from gim.errors import UserError


def config_dir() -> Path:
    """The ``conf/`` folder: inside the installed package, else the repository's."""
    env = os.environ.get("GIM_CONFIG_DIR")
    if env:
        return Path(env).resolve()
    here = Path(__file__).resolve().parent
    for candidate in (here / "conf", here.parent / "conf"):
        if (candidate / "config.yaml").is_file():
            return candidate
    raise UserError("cannot find the config folder conf/; set GIM_CONFIG_DIR to it")
