"""pyserial URL handlers of sorx: sim:// is the twin, speaking the board's protocol."""
