"""Atomic writes: write to a temporary name beside the target, then rename.

A failed or interrupted write leaves the previous file (if any) untouched and
no half-written file behind.

Inside :func:`publish_set` every :func:`atomic_path` write is kept under its
temporary name (``.<stem>.<random><suffix>.part`` beside the target) until the set
closes; only when every file of the set has been written are they renamed onto
their targets, one after the other. A stage that fails or is interrupted
part-way therefore publishes nothing: its earlier outputs stay as they were, as
one consistent set. ``dfpipe.cli.main`` runs every stage inside one set.

A write that fails at the operating-system level (read-only or full folder,
missing folder, an HDF5/netCDF or GDAL write error) raises :class:`OutputError`
naming the target; the CLI prints it as one line and exits with status 4.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

PART = ".part"


class OutputError(Exception):
    """An output file could not be written. The CLI prints ``cannot write <path>: <reason>``, exit 4."""

    def __init__(self, path: str | os.PathLike, reason: str):
        self.path = str(path)
        self.reason = " ".join(str(reason).split()) or "write failed"
        super().__init__(f"cannot write {self.path}: {self.reason}")


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__


def is_write_error(exc: BaseException) -> bool:
    """OSError, a GDAL (rasterio) error, or an HDF5/netCDF library error raised while writing."""
    if isinstance(exc, OSError):
        return True
    mod = type(exc).__module__ or ""
    if mod.startswith(("rasterio", "netCDF4", "h5py", "h5netcdf")):
        return True
    return isinstance(exc, RuntimeError) and any(w in str(exc) for w in ("NetCDF", "HDF"))


class _Set:
    def __init__(self) -> None:
        self.pending: list[tuple[Path, Path]] = []  # (temporary, target)

    def discard(self) -> None:
        for tmp, _ in self.pending:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self.pending.clear()

    def commit(self) -> None:
        while self.pending:
            tmp, target = self.pending[0]
            try:
                os.replace(tmp, target)
            except OSError as exc:
                raise OutputError(target, _reason(exc)) from exc
            self.pending.pop(0)


_open_sets: list[_Set] = []


@contextlib.contextmanager
def publish_set() -> Iterator[None]:
    """Publish every atomic write inside as one set: all renamed at the end, or none on an exception.

    Sets nest: an inner set joins the outermost one. The temporaries of a set that ends in an
    exception (an error, KeyboardInterrupt, or the SIGTERM exception of ``dfpipe.cli``) are removed.
    """
    if _open_sets:
        yield
        return
    s = _Set()
    _open_sets.append(s)
    try:
        yield
        _open_sets.pop()
        s.commit()
    except BaseException:
        if _open_sets and _open_sets[-1] is s:
            _open_sets.pop()
        s.discard()
        raise


@contextlib.contextmanager
def outside_publish_set() -> Iterator[None]:
    """Atomic writes inside publish at once, not with the open set: scratch files a stage writes and
    reads back itself (``dfpipe compile``'s tiny cases), which are no outputs of the stage."""
    saved = _open_sets[:]
    _open_sets.clear()
    try:
        yield
    finally:
        _open_sets[:] = saved


def pending_targets() -> list[Path]:
    """Targets written in the open set and not yet renamed (empty outside a set)."""
    return [t for _, t in _open_sets[-1].pending] if _open_sets else []


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename onto ``path`` on success.

    Inside :func:`publish_set` the rename waits until the set closes. A failed write raises
    :class:`OutputError` (see :func:`is_write_error`) and leaves no temporary behind.
    """
    target = Path(path)
    suffix = target.suffix if suffix is None else suffix
    tmp_path: Path | None = None
    handed_over = False
    try:
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=suffix + PART, dir=target.parent)
            tmp_path = Path(tmp)
            os.close(fd)
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs are ordinary files
        except OSError as exc:
            raise OutputError(target, _reason(exc)) from exc
        try:
            yield tmp_path
        except Exception as exc:
            if isinstance(exc, OutputError) or not is_write_error(exc):
                raise
            raise OutputError(target, _reason(exc)) from exc
        if _open_sets:
            _open_sets[-1].pending.append((tmp_path, target))
            handed_over = True
        else:
            try:
                os.replace(tmp_path, target)
            except OSError as exc:
                raise OutputError(target, _reason(exc)) from exc
    finally:
        if tmp_path is not None and not handed_over:
            with contextlib.suppress(OSError):
                tmp_path.unlink(missing_ok=True)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def save_figure(fig, path: str | os.PathLike, dpi: int = 110, close: bool = True, **kwargs) -> Path:
    """Write a matplotlib figure as PNG atomically (and close it unless asked not to)."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=dpi, **kwargs)
    finally:
        if close:
            import matplotlib.pyplot as plt

            plt.close(fig)
    return Path(path)


def _probe_folder(folder: Path, target: Path) -> None:
    """Write and remove a probe file in ``folder``, or in its nearest existing ancestor when it is yet
    to be made (nothing is created: a stage that stops on bad input leaves no folder behind).
    Permission bits do not tell: root ignores them, a read-only mount does not."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(target, f"{existing} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".dfpipe-probe.", suffix=PART, dir=existing)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(target, _reason(exc)) from exc


def check_writable(files=(), folders=()) -> None:
    """Before a stage runs: each output file is not a folder and its folder takes new files; each output
    folder is not a file and takes new files. Raises :class:`OutputError` (exit 4) naming the path."""
    for f in files:
        p = Path(f)
        if p.is_dir():
            raise OutputError(p, "is a folder, not a file (remove it or choose another output name)")
        _probe_folder(p.parent, p)
    for d in folders:
        p = Path(d)
        if p.exists() and not p.is_dir():
            raise OutputError(p, "is a file, not a folder")
        _probe_folder(p, p)
