"""A recorded MCAP read record by record up to its first unreadable byte: what a
recording holds (for `sorx recording summary`) however its run ended, and a complete,
indexed copy of it (`sorx recording repair`) written with the mcap library's writer."""
import json
import os

COMPLETE = "complete"       # closed: summary, index and footer
UNCLOSED = "unclosed"       # a kill between flushes: readable, no index
TORN = "torn"               # a kill inside a write: unreadable bytes at the end


class Scan:
    def __init__(self, path):
        self.path = path
        self.size = 0
        self.good_bytes = 0          # the file up to the end of its last whole record
        self.status = TORN
        self.error = None
        self.header = None
        self.schemas = {}            # id -> mcap Schema
        self.channels = {}           # id -> mcap Channel
        self.messages = []           # mcap Message, in file order
        self.metadata = []
        self.attachments = []

    def counts(self):
        out = {}
        for m in self.messages:
            out[m.channel_id] = out.get(m.channel_id, 0) + 1
        return out

    def json_messages(self, topic):
        ids = [c.id for c in self.channels.values() if c.topic == topic]
        return [json.loads(m.data) for m in self.messages if m.channel_id in ids]


def scan(path):
    """Every record of `path` up to the first one that cannot be read whole."""
    from mcap.records import (Attachment, Channel, Chunk, Footer, Header, Message, Metadata,
                              Schema)
    from mcap.stream_reader import StreamReader, breakup_chunk
    s = Scan(path)
    with open(path, "rb") as f:
        s.size = os.fstat(f.fileno()).st_size
        reader = StreamReader(f, emit_chunks=True, record_size_limit=max(s.size, 1))
        try:
            for rec in reader.records:
                inner = breakup_chunk(rec) if isinstance(rec, Chunk) else [rec]
                for r in inner:
                    if isinstance(r, Schema):
                        s.schemas[r.id] = r
                    elif isinstance(r, Channel):
                        s.channels[r.id] = r
                    elif isinstance(r, Message):
                        s.messages.append(r)
                    elif isinstance(r, Metadata):
                        s.metadata.append(r)
                    elif isinstance(r, Attachment):
                        s.attachments.append(r)
                    elif isinstance(r, Header):
                        s.header = r
                    elif isinstance(r, Footer):
                        s.status = COMPLETE if r.summary_start else UNCLOSED
                s.good_bytes = f.tell()
            s.good_bytes = f.tell()
        except Exception as e:       # a torn record: EndOfFile, a bad length, bad zstd
            s.error = "%s: %s" % (type(e).__name__, e) if str(e) else type(e).__name__
    # a message whose channel was lost with a torn chunk cannot be placed
    s.messages = [m for m in s.messages if m.channel_id in s.channels]
    return s


def summary(s):
    """What a recording holds, as a dict (`sorx recording summary --json`)."""
    counts = s.counts()
    times = [m.log_time for m in s.messages]
    meta = {}
    for m in s.metadata:
        meta.update(m.metadata)
    verdict = None
    events = s.json_messages("/sorx/event")
    if events:
        verdict = events[-1].get("text")
    chans = []
    for cid in sorted(s.channels):
        c = s.channels[cid]
        sch = s.schemas.get(c.schema_id)
        chans.append({"topic": c.topic, "schema": sch.name if sch else "",
                      "encoding": c.message_encoding, "messages": counts.get(cid, 0)})
    return {"file": s.path, "status": s.status, "bytes": s.size,
            "unreadable_bytes": s.size - s.good_bytes if s.status == TORN else 0,
            "messages": len(s.messages),
            "duration_s": (max(times) - min(times)) / 1e9 if times else 0.0,
            "start_utc": meta.get("start_utc"), "verdict": verdict,
            "channels": chans, "metadata": meta}


def repair(s, out_path):
    """A complete, indexed MCAP of everything `s` read, at out_path (written beside it,
    then moved into place)."""
    from mcap.writer import CompressionType, Writer
    tmp = out_path + ".repairing"
    with open(tmp, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        h = s.header
        w.start(profile=h.profile if h else "", library=(h.library if h else "") or "sorx")
        sids = {}
        for sid, sch in s.schemas.items():
            sids[sid] = w.register_schema(sch.name, sch.encoding, sch.data)
        cids = {}
        for cid, c in s.channels.items():
            cids[cid] = w.register_channel(c.topic, c.message_encoding,
                                           sids.get(c.schema_id, 0), c.metadata)
        for m in s.messages:
            w.add_message(cids[m.channel_id], log_time=m.log_time, data=m.data,
                          publish_time=m.publish_time, sequence=m.sequence)
        for md in s.metadata:
            w.add_metadata(md.name, md.metadata)
        for a in s.attachments:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        w.finish()
    os.replace(tmp, out_path)
