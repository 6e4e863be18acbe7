"""Build a scripted host's byte schedule (CPython side) for ScriptedStream.

The host holds a session as a real one does: its first command is preceded by a
HELLO that opens one, and every frame carries the session the board will have given
(board_harness starts the firmware's session ids at 0, so the n-th opened is n)."""
from sorx import messages as M
from sorx import protocol as P

_SESSIONLESS = (P.STOP,)


class Script:
    def __init__(self, auto_hello=True):
        self.at = {}
        self.seq = 0
        self.sent = {}          # seq -> (tick, type, fields)
        self.session = 0        # the session the board gave (0: none yet)
        self.opened = 0         # sessions opened so far
        self.auto_hello = auto_hello

    def send(self, tick, msg_type, session=None, **fields):
        if msg_type == P.HELLO:
            fields.setdefault("take", True)
            if fields["take"]:
                self.opened += 1
                self.session = self.opened
        elif self.auto_hello and not self.session and msg_type not in _SESSIONLESS:
            self.send(tick, P.HELLO)
        self.seq += 1
        s = self.session if session is None else session
        self.at.setdefault(tick, []).append(M.encode(msg_type, self.seq, s, **fields))
        self.sent[self.seq] = (tick, msg_type, fields)
        return self.seq

    def heartbeats(self, start, stop, every=10):
        for t in range(start, stop, every):
            self.send(t, P.HEARTBEAT)

    def build(self, n_ticks):
        """(data, sched) for ScriptedStream: sched is flat tick, start, end triples."""
        data = bytearray()
        sched = []
        for k in sorted(t for t in self.at if t < n_ticks):
            a = len(data)
            for w in self.at[k]:
                data += w
            sched += [k, a, len(data)]
        return bytes(data), sched
