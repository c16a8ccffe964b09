"""``python -m smcflow ARGS``: the ``smcflow`` command, as ``python -m smcflow.cli`` (the same
messages and exit codes)."""
from smcflow.cli.main import main

main()
