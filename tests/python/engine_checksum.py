"""The engine's file checksum (root attribute `checksum`), computed here from
its definition in docs/file_formats.md ("Checksum") with h5py and hashlib,
independently of the engine's code: the tests compare the two, and use this
one to re-seal files they edit on purpose (another engine version or
format, a stored dt)."""
import hashlib
import struct

import h5py
import numpy as np


def _u64(v):
    return struct.pack("<Q", v)


def _text(s):
    b = s.encode() if isinstance(s, str) else bytes(s)
    return _u64(len(b)) + b


def _shape(shape):
    return _u64(len(shape)) + b"".join(_u64(d) for d in shape)


def _value(dtype, shape, value):
    if h5py.check_string_dtype(dtype) is not None or dtype.kind in "SO":
        items = np.asarray(value, dtype=object).reshape(-1) if shape else [value]
        return b"s" + _shape(shape) + b"".join(_text(v) for v in items)
    if dtype.kind not in "iuf":
        raise ValueError(f"no checksum for dtype {dtype}")
    data = np.asarray(value, dtype=dtype.newbyteorder("<")).tobytes()
    return dtype.kind.encode() + _u64(dtype.itemsize) + _shape(shape) + data


def _attributes(obj, path):
    out = b""
    for name in sorted(obj.attrs.keys(), key=lambda n: n.encode()):
        if path == "/" and name == "checksum":
            continue
        aid = h5py.h5a.open(obj.id, name.encode())
        out += b"A" + _text(name) + _value(aid.dtype, aid.shape, obj.attrs[name])
    return out


def _walk(obj, path):
    if isinstance(obj, h5py.Dataset):
        return b"D" + _text(path) + _value(obj.dtype, obj.shape, obj[()]) + _attributes(obj, path)
    out = b"G" + _text(path) + _attributes(obj, path)
    for name in sorted(obj.keys(), key=lambda n: n.encode()):
        out += _walk(obj[name], ("/" if path == "/" else path + "/") + name)
    return out


def checksum(f):
    """'sha256:<hex>' of an open h5py.File."""
    return "sha256:" + hashlib.sha256(_walk(f, "/")).hexdigest()


def reseal(path):
    """Rewrites the checksum of a file edited on purpose."""
    with h5py.File(path, "r+") as f:
        f.attrs["checksum"] = checksum(f)
