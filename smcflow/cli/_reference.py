"""The command-line reference ``docs/cli.md``, generated from the commands themselves.

``python -m smcflow.cli._reference > docs/cli.md`` rewrites it; a test checks that the file in the
repository is what the code generates, so the reference cannot drift from the options.
"""
from __future__ import annotations

import click

__all__ = ["cli_reference"]

_WIDTH = 100

_PREAMBLE = """# The `smcflow` command

Generated from the code by `python -m smcflow.cli._reference > docs/cli.md` (a test checks that
it is up to date). The conventions shared by every sub-command are defined once in
`smcflow/cli/_options.py` (see `docs/design.md` §6):

- a bare number is SI; a unit suffix is accepted (`6.4mm`, `95g`, `0.5mm/s`, `1000Pa.s`); a value
  outside its plausible range is refused with the unit it looks like and what to write;
- `--json FILE` writes the JSON document (`-`: stdout); `--out DIR` is a results folder; `--quiet`;
- smcflow never deletes or overwrites a file it did not write, and one run at a time uses a folder;
- a mistake is one `error:` line (exit code 2; 1 for a file system error, 130 for Ctrl-C).
"""


def _help(cmd: click.Command, path: str) -> str:
    ctx = click.Context(cmd, info_name=path, terminal_width=_WIDTH, max_content_width=_WIDTH)
    return cmd.get_help(ctx)


def cli_reference() -> str:
    """The Markdown text of ``docs/cli.md``."""
    from smcflow.cli.main import cli

    root = click.Context(cli, info_name="smcflow")
    parts = [_PREAMBLE]
    for name in cli.list_commands(root):
        cmd = cli.get_command(root, name)
        parts.append(f"## smcflow {name}\n\n```\n{_help(cmd, 'smcflow ' + name)}\n```\n")
        if isinstance(cmd, click.Group):
            for sub in cmd.list_commands(root):
                parts.append(f"### smcflow {name} {sub}\n\n```\n"
                             f"{_help(cmd.get_command(root, sub), f'smcflow {name} {sub}')}\n```\n")
    return "\n".join(parts)


if __name__ == "__main__":
    print(cli_reference(), end="")
