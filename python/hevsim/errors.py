"""The exceptions hevsim raises, and the diagnostics of a configuration error."""
from typing import NamedTuple, Optional


class Diagnostic(NamedTuple):
    """One configuration problem, as the CLI prints it: ``file:line:col: error: path: message``.

    ``file`` is the scenario file, ``<dict>`` / ``<dict:key.path>`` for a scenario given as a dict,
    or ``<--set ...>`` for an override; ``line`` and ``column`` are 1-based (None when unknown).
    """
    file: str
    line: Optional[int]
    column: Optional[int]
    path: str
    message: str

    def __str__(self):
        where = self.file
        if self.line:
            where += f":{self.line}"
            if self.column:
                where += f":{self.column}"
        return f"{where}: error: {self.path + ': ' if self.path else ''}{self.message}"


class HevsimError(Exception):
    """Base of the errors hevsim raises."""


class ConfigError(HevsimError, ValueError):
    """A scenario (or matrix) has problems; nothing ran. ``.diagnostics`` lists all of them."""

    def __init__(self, diagnostics, message=None):
        self.diagnostics = list(diagnostics)
        n = len(self.diagnostics)
        if message is None:
            message = "\n".join(str(d) for d in self.diagnostics)
            message += f"\n{n} error{'s' if n != 1 else ''}; nothing was run" if n else "configuration error"
        super().__init__(message)


class InputError(HevsimError, ValueError):
    """A file, folder or argument given to hevsim cannot be used (an output folder that is not
    hevsim's, a damaged results file, an option out of range); the message names it."""


class PluginError(HevsimError):
    """A plugin library could not be loaded or used."""


class RunError(HevsimError, RuntimeError):
    """A run failed after its configuration was accepted (the message names plugin, step and value).

    When a Python strategy raised, that exception is the ``__cause__``.
    """
