"""The ``smcflow`` command: one module per sub-command (see ``main.py``)."""
