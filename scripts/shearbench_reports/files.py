"""Writing the reports' files: whole or not at all.

atomic_write(path, text) and atomic_open(path) write into a new temporary file
in the target's own folder (so the rename stays on one file system), flush and
fsync it, then os.replace it onto the target: a reader sees the old file or the
new one, never a part, and a failure (an exception while writing, a full disk)
leaves the old file as it was and no temporary behind. The file is created with
mode 0666 less the umask, as open() would create it (0644 under umask 022), not
the 0600 of tempfile.mkstemp. Text is UTF-8 and written as given: no newline
translation, so "\\r\\n" from a csv writer stays "\\r\\n".
"""

import contextlib
import os
import secrets


def _temporary_for(path):
    """A new file beside path, opened for writing with mode 0666 & ~umask: (fd, name)."""
    folder, name = os.path.split(os.path.abspath(path))
    while True:
        temporary = os.path.join(folder, f".{name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), temporary
        except FileExistsError:
            continue


def _sync_folder(folder):
    """Makes the rename itself durable where the platform allows it (best effort)."""
    try:
        handle = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    except OSError:
        pass
    finally:
        os.close(handle)


@contextlib.contextmanager
def atomic_open(path):
    """with atomic_open(path) as out: out.write(...) -- path is replaced when the block ends
    without an exception; on an exception the temporary is removed and path is untouched."""
    handle, temporary = _temporary_for(path)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as out:
            yield out
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(temporary)
        raise
    _sync_folder(os.path.dirname(os.path.abspath(path)))


def atomic_write(path, text):
    """Replaces path with text, atomically (the module docstring)."""
    with atomic_open(path) as out:
        out.write(text)
