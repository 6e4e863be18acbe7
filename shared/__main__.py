"""`python -m sorx`: the desktop command line (not copied to a board)."""
from sorx.desktop.cli import main

main()
