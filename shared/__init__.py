"""sorx: control core for soft pneumatic legged robots (SoRX, Liu & Karydis).

This package runs unchanged on MicroPython/CircuitPython boards and on CPython. It has
no dependencies; the desktop (`sorx.desktop`) and the twin (`sorx.sim2d`) build on it.
"""
__version__ = "0.1.0"
