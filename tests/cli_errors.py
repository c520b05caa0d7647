"""The one shape every command-line error has."""

from __future__ import annotations


def assert_one_line_error(result, *words: str) -> str:
    """Exit code 2, no traceback, and exactly one line on stderr holding every one of
    ``words``; gives the line."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert "Traceback" not in result.output
    assert result.stderr.endswith("\n") and result.stderr.count("\n") == 1, repr(result.stderr)
    line = result.stderr.rstrip("\n")
    for word in words:
        assert word in line, line
    return line
