"""What the command-line programs (``train.py``, ``evaluate.py``, ``sweep.py``, ``tune.py``)
share: the quiet start, one-line errors, exit codes. Imports only the standard library, so
a program imports it before its seconds of other imports."""
