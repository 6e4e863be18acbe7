"""The `sorx` command line's commands, one group or command a file (`cmd_*.py`); the
libraries they drive live one level up, in sorx.desktop."""
