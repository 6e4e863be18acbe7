"""Firmware files copied to the board by `sorx deploy` (this file itself is not copied)."""
