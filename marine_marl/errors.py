"""The project's own error types: every bad input is reported as one of these, never a bare traceback."""

from __future__ import annotations


class MarineMarlError(Exception):
    """Base class of every error the project raises for bad input."""


class InputError(MarineMarlError):
    """Bad input, located: the file, the key path (``ships[1].start``) and the line where known."""

    def __init__(self, problem: str, file: str | None = None, key: str | None = None, line: int | None = None):
        self.problem = problem
        self.file = file
        self.key = key
        self.line = line
        super().__init__(self.format())

    def format(self) -> str:
        where = str(self.file) if self.file else "<input>"
        if self.line is not None:
            where += f":{self.line}"
        if self.key:
            where += f": {self.key}"
        return f"{where}: {self.problem}"


class ScenarioError(MarineMarlError):
    """One or more problems in a scenario file; ``errors`` lists each as an InputError."""

    def __init__(self, errors: list[InputError]):
        self.errors = errors
        super().__init__("\n".join(e.format() for e in errors))


class ChartError(InputError):
    """A chart (GeoJSON map) that is missing or malformed."""


def read_yaml_mapping(path, what: str) -> dict:
    """The mapping a small YAML config file holds (empty file: {}); an InputError naming the file when it cannot be
    read or parsed, or holds something else. ``what`` names the kind of file in the message."""
    from pathlib import Path

    import yaml

    try:
        doc = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise InputError(f"cannot read the {what}: {e}", file=str(path)) from None
    if not isinstance(doc, dict):
        raise InputError(f"the {what} must be a mapping of settings", file=str(path))
    return doc
