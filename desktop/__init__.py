"""The companion computer's side of sorx: the `sorx` CLI, the serial link, mocap, logs, plots."""
