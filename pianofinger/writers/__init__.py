"""Writers: results into files, always atomically and never over the input."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_atomic(path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file renamed into place.

    A reader never sees a half-written file, and a failure leaves no partial output.
    """
    path = Path(path)
    mode = "wb" if isinstance(data, bytes) else "w"
    handle = tempfile.NamedTemporaryFile(mode, dir=path.parent, prefix=f".{path.name}.", delete=False,
                                         **({} if mode == "wb" else {"encoding": "utf-8"}))
    try:
        with handle:
            handle.write(data)
        os.chmod(handle.name, 0o666 & ~_umask())  # temporary files are private; outputs are not
        os.replace(handle.name, path)
    except BaseException:
        Path(handle.name).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
