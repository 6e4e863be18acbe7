"""The fixed facts of SoRX (SPEC sections 1-2): legs, sides, tripods, channels.

Body frame per ROS REP-103: x forward, y left, z up. Legs 1-3 are on the right
(1 front, 2 middle, 3 rear), legs 4-6 on the left (4 rear, 5 middle, 6 front).
Channels are numbered 1..8 as in the paper; index ``ch - 1`` into any per-channel buffer.
"""
from ._compat import const

N_CHANNELS = const(8)
N_LEGS = const(6)

EXTENSION = const(0)
BENDING = const(1)
PART_NAMES = ("extension", "bending")

RIGHT = const(-1)
LEFT = const(1)

TRIPOD_A = (1, 3, 5)
TRIPOD_B = (2, 4, 6)
TRIPODS = {"A": TRIPOD_A, "B": TRIPOD_B}

# leg -> (side, position along the body: +1 front, 0 middle, -1 rear)
LEG_PLACE = {
    1: (RIGHT, 1), 2: (RIGHT, 0), 3: (RIGHT, -1),
    4: (LEFT, -1), 5: (LEFT, 0), 6: (LEFT, 1),
}

# channel -> (part, legs fed); SPEC section 2 table
CHANNELS = {
    1: (EXTENSION, (4, 6)),
    2: (BENDING, (4, 6)),
    3: (EXTENSION, (1, 3)),
    4: (BENDING, (1, 3)),
    5: (EXTENSION, (2,)),
    6: (BENDING, (2,)),
    7: (EXTENSION, (5,)),
    8: (BENDING, (5,)),
}


def channel_for(leg, part):
    """The channel that feeds `part` (EXTENSION or BENDING) of `leg`."""
    for ch in CHANNELS:
        p, legs = CHANNELS[ch]
        if p == part and leg in legs:
            return ch
    raise ValueError("no channel feeds leg %r part %r" % (leg, part))


def tripod_of(leg):
    return "A" if leg in TRIPOD_A else "B"


def tripod_sides(tripod):
    """(double-leg side legs, single leg) of a tripod, e.g. A -> ((1, 3), 5)."""
    legs = TRIPODS[tripod]
    right = [l for l in legs if LEG_PLACE[l][0] == RIGHT]
    left = [l for l in legs if LEG_PLACE[l][0] == LEFT]
    if len(right) == 2:
        return tuple(right), left[0]
    return tuple(left), right[0]


def leg_attachment_mm(leg, body_length_mm, body_width_mm):
    """(x, y) of a leg's attachment on the planar body frame, body frame, mm."""
    side, along = LEG_PLACE[leg]
    return (along * body_length_mm / 2.0, side * body_width_mm / 2.0)
