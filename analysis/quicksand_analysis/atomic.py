"""Atomic output: write to a temporary sibling, rename on success.

A killed or failing step then leaves either the previous file or nothing, never
a truncated file that looks complete.
"""

import contextlib
import os
import tempfile


@contextlib.contextmanager
def atomic_path(final_path):
    """Yield a temporary path next to ``final_path``; rename it into place on success.

    The temporary name keeps the final suffix (so tools that dispatch on it,
    e.g. matplotlib, still work) and starts with a dot so globbing for outputs
    does not pick it up. On any exception the temporary file is removed.
    """
    final_path = os.fspath(final_path)
    directory = os.path.dirname(os.path.abspath(final_path))
    os.makedirs(directory, exist_ok=True)
    base = os.path.basename(final_path)
    stem, suffix = os.path.splitext(base)
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{suffix}", dir=directory)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())       # mkstemp makes 0600; outputs are ordinary files
    try:
        yield tmp
        _sync(tmp)
        os.replace(tmp, final_path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            # One line naming the output and the cause (h5py's messages span
            # lines and name the temporary).
            cause = os.strerror(exc.errno) if exc.errno else str(exc).splitlines()[0]
            raise OSError(exc.errno, cause, final_path) from None
        raise


def _sync(path):
    """The file's data on the device before it takes the final name (a full
    disk can show only here)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(final_path, text):
    """Atomically write ``text`` (UTF-8) to ``final_path``."""
    with atomic_path(final_path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
