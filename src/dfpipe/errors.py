"""One error type for bad user input: it names the file and the key."""

from __future__ import annotations


class InputError(Exception):
    """Bad user input. The CLI prints it as one line and exits with status 2.

    file: the file at fault (scene, raster, CSV); key: the key, column or block
    inside it (dotted path such as ``terrain.cell_size``), or None.
    """

    def __init__(self, message: str, file: str | None = None, key: str | None = None):
        self.file = None if file is None else str(file)
        # a key with a newline or another control character is shown quoted, so the message stays one line
        self.key = key if key is None or str(key).isprintable() else repr(str(key))
        self.message = " ".join(str(message).split())  # one line, always
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ": ".join(p for p in (self.file, self.key) if p)
        return f"{where}: {self.message}" if where else self.message


class SolverError(RuntimeError):
    """A solver met a state it cannot continue from (non-finite value, blow-up)."""
