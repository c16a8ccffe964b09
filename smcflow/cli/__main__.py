"""``python -m smcflow.cli ARGS``: the ``smcflow`` command without its console script (a source
tree on ``PYTHONPATH``, a virtual environment not on ``PATH``); the same messages and exit codes."""
from smcflow.cli.main import main

main()
