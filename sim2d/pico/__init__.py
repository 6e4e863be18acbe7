"""The emulated Raspberry Pi Pico: the stock MicroPython build running the exact
firmware `sorx deploy` puts on a board, in rp2040js, with the twin as its plant."""
