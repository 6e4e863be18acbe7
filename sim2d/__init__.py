"""The desktop twin of SoRX: pneumatics, legs and a pymunk top-down body, driven by the core's own tick."""
