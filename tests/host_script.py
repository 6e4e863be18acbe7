"""Build a scripted host's byte schedule (CPython side) for ScriptedStream."""
from sorx import messages as M
from sorx import protocol as P


class Script:
    def __init__(self):
        self.at = {}
        self.seq = 0
        self.sent = {}          # seq -> (tick, type, fields)

    def send(self, tick, msg_type, **fields):
        self.seq += 1
        self.at.setdefault(tick, []).append(M.encode(msg_type, self.seq, **fields))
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
