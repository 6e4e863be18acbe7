"""The emulated Pico's flash file system: a littlefs image of a staged board tree
(what `sorx deploy --dry-run --stage DIR` writes), where MicroPython's rp2 port
mounts it as /."""
import os

FS_OFFSET = 0xA0000        # the rp2 port's file system starts here in flash
BLOCK_SIZE = 4096
BLOCK_COUNT = 352
FS_BYTES = BLOCK_SIZE * BLOCK_COUNT


def build(tree):
    """The littlefs image (bytes) holding every file under the folder `tree`."""
    from littlefs import LittleFS
    fs = LittleFS(block_size=BLOCK_SIZE, block_count=BLOCK_COUNT)
    for dirpath, dirnames, filenames in os.walk(tree):
        rel = os.path.relpath(dirpath, tree).replace(os.sep, "/")
        if rel != ".":
            fs.makedirs(rel, exist_ok=True)
        for name in sorted(filenames):
            with open(os.path.join(dirpath, name), "rb") as f:
                data = f.read()
            path = name if rel == "." else rel + "/" + name
            with fs.open(path, "wb") as out:
                out.write(data)
    return bytes(fs.context.buffer)


def files(data):
    """{path: bytes} of every file in the littlefs image `data` (as the board left it)."""
    from littlefs import LittleFS
    fs = LittleFS(block_size=BLOCK_SIZE, block_count=BLOCK_COUNT, mount=False)
    fs.context.buffer[:len(data)] = data
    fs.mount()
    out = {}
    for root, _dirs, names in fs.walk("/"):
        for name in names:
            path = (root.rstrip("/") + "/" + name).lstrip("/")
            with fs.open(path, "rb") as f:
                out[path] = f.read()
    return out
