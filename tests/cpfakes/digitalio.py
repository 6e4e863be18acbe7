"""A fake CircuitPython `digitalio`: outputs remember their level by pin name; a
write can be made to raise (FAULT = [first_write, n_writes])."""
LEVELS = {}
WRITES = [0]
FAULT = [-1, 0]


def reset_state():
    LEVELS.clear()
    WRITES[0] = 0
    FAULT[0], FAULT[1] = -1, 0


def level(name):
    return LEVELS.get(name, False)


class DigitalInOut:
    def __init__(self, pin):
        self.name = pin.name

    def switch_to_output(self, value=False):
        LEVELS[self.name] = bool(value)

    @property
    def value(self):
        return LEVELS[self.name]

    @value.setter
    def value(self, v):
        n = WRITES[0]
        WRITES[0] = n + 1
        if FAULT[0] >= 0 and FAULT[0] <= n and (FAULT[1] == 0 or n < FAULT[0] + FAULT[1]):
            raise OSError(5)
        LEVELS[self.name] = bool(v)
