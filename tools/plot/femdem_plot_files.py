"""Checked input and output files of the plotting tools (tools/plot): every error is one line
`prog: FILE: what is wrong (expected ...)` and exit 1, never a traceback; a picture is written to
a temporary beside its name and renamed only once complete."""
import os
import sys
import tempfile

PICTURE_TYPES = (".png", ".pdf", ".svg")


class FileError(Exception):
    """An error about one file; the message reads `FILE: what is wrong (expected ...)`."""


def check_input(path, expected):
    """path is a readable, non-empty regular file."""
    if os.path.isdir(path):
        raise FileError(f"{path}: is a directory (expected {expected})")
    if not os.path.exists(path):
        raise FileError(f"{path}: no such file (expected {expected})")
    try:
        with open(path, "rb") as f:
            empty = not f.read(1)
    except OSError as e:
        raise FileError(f"{path}: cannot read: {e.strerror or e}") from None
    if empty:
        raise FileError(f"{path}: empty file (expected {expected})")


def check_output(path, picture=True):
    """Checked before any work: a failure here costs nothing and leaves path as it was."""
    folder = os.path.dirname(path) or "."
    ext = os.path.splitext(path)[1].lower()
    if picture and ext not in PICTURE_TYPES:
        raise FileError(f"{path}: unknown picture type '{ext}' (expected a name ending in "
                        f"{', '.join(PICTURE_TYPES)})")
    if os.path.isdir(path):
        raise FileError(f"{path}: is a directory (expected the name of a file to write)")
    if not os.path.isdir(folder):
        raise FileError(f"{path}: cannot write: no folder {folder} (expected an existing folder)")
    if not os.access(folder, os.W_OK):
        raise FileError(f"{path}: cannot write: folder {folder} is not writable")


def write_atomic(path, write):
    """write(tmp) into a temporary beside path, renamed onto path only once complete: a failed
    write removes the temporary and leaves an existing path untouched."""
    folder, name = os.path.split(path)
    stem, ext = os.path.splitext(name)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{ext}", dir=folder or ".")
    except OSError as e:
        raise FileError(f"{path}: cannot write: {e.strerror or e}") from None
    os.close(fd)
    try:
        write(tmp)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # mkstemp's 0600 would make the picture private
        os.replace(tmp, path)
    except OSError as e:
        raise FileError(f"{path}: cannot write: {e.strerror or e}") from None
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def run_main(prog, body):
    """body() -> exit status; every error becomes one line `prog: ...` and exit 1."""
    try:
        return body()
    except FileError as e:
        message = str(e)
    except ImportError as e:
        message = f"needs the Python module {e.name} ({sys.executable}: set FEMDEM_PLOT_PYTHON)"
    except MemoryError:
        message = "out of memory"
    except Exception as e:  # a last resort: a message, never a traceback
        message = f"unexpected error: {type(e).__name__}: {e}"
    print(f"{prog}: {message}", file=sys.stderr)
    return 1
