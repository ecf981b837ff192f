"""Where the animkit command-line tool is: the batch runner's workers run it per item."""
import os
import shutil


def cli_path():
    """The animkit executable: $ANIMKIT_CLI, else the one this package was built or installed
    with (animkit/_config.py, written by CMake), else `animkit` on PATH."""
    env = os.environ.get("ANIMKIT_CLI")
    if env:
        return env
    try:
        from . import _config
        path = _config.cli_path()
        if path and os.access(path, os.X_OK):
            return path
    except ImportError:
        pass
    found = shutil.which("animkit")
    if found:
        return found
    raise FileNotFoundError("the animkit command-line tool was not found: set ANIMKIT_CLI or put animkit on PATH")
