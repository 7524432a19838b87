"""Reading damaged run files: what a file cut short or overwritten in part still holds (vdwdrop.io)."""

from __future__ import annotations

import io
import os


class _ZeroPaddedFile(io.RawIOBase):
    """A file cut short, read as if it had its recorded size, the missing bytes zero. HDF5 then opens
    it without its single-writer/multiple-reader mode, whose readers retry (for minutes) a metadata
    read that fails its checksum; here such a read fails at once."""

    def __init__(self, path, size):
        self._real = os.path.getsize(path)
        self._file = open(path, "rb")
        self._size = size
        self._pos = 0

    def readable(self):
        return True

    def seekable(self):
        return True

    def seek(self, offset, whence=0):
        self._pos = offset if whence == 0 else self._pos + offset if whence == 1 else self._size + offset
        return self._pos

    def tell(self):
        return self._pos

    def readinto(self, buffer):
        n = min(len(buffer), max(0, self._size - self._pos))
        got = 0
        if self._pos < self._real:
            self._file.seek(self._pos)
            data = self._file.read(min(n, self._real - self._pos))
            got = len(data)
            buffer[:got] = data
        buffer[got:n] = bytes(n - got)
        self._pos += n
        return n

    def close(self):
        self._file.close()
        super().close()


def _readable_prefix(ds):
    """The longest readable leading part of a dataset along its first axis (bisection), or None."""
    try:
        return ds[()]
    except Exception:
        pass
    try:
        n = ds.shape[0] if ds.shape else 0
    except Exception:
        return None
    lo, hi = 0, n  # ds[:lo] reads; ds[:hi + 1] does not
    while lo < hi:
        mid = (lo + hi + 1) // 2
        try:
            ds[:mid]
            lo = mid
        except Exception:
            hi = mid - 1
    return ds[:lo] if lo > 0 else None


def _read_group(f, name, damage):
    """The datasets of group `name` as arrays; each unreadable one goes to `damage` with its error (and
    a readable leading part, if any, into the result)."""
    out = {}
    try:
        group = f[name]
        keys = list(group)
    except Exception as err:
        damage.append(f"{name} ({err})")
        return out
    for k in keys:
        try:
            out[k] = group[k][()]
        except Exception as err:
            damage.append(f"{name}/{k} ({err})")
            try:
                part = _readable_prefix(group[k])
            except Exception:
                part = None
            if part is not None and len(part):
                out[k] = part
    return out


def _rows_before(ds, eof):
    """Leading rows of `ds` stored wholly below byte `eof` of a file cut short."""
    dsid = ds.id
    if not ds.shape:
        return 0
    if ds.chunks is None:
        off = dsid.get_offset()
        return ds.shape[0] if off is not None and off + dsid.get_storage_size() <= eof else 0
    inside = {}
    for i in range(dsid.get_num_chunks()):
        info = dsid.get_chunk_info(i)
        inside[info.chunk_offset[0]] = info.byte_offset + info.size <= eof
    rows = 0
    while rows < ds.shape[0] and inside.get(rows, False):
        rows += ds.chunks[0]
    return min(rows, ds.shape[0])


def _read_group_before(f, name, eof, damage):
    """The leading parts of the datasets of group `name` that lie before the cut `eof`. What is
    incomplete goes to `damage` in one entry for the group: how many arrays lost rows, and the
    fewest rows any of them keeps."""
    out = {}
    try:
        group = f[name]
        keys = list(group)
    except Exception:
        damage.append(f"{name} (its index lies beyond the cut)")
        return out
    short = []  # (rows kept, rows recorded or None where even the shape is lost)
    for k in keys:
        try:
            ds = group[k]
            total = ds.shape[0] if ds.shape else 0
            rows = _rows_before(ds, eof)
            if rows:
                out[k] = ds[:rows]
        except Exception:  # its chunk index or data lie beyond the cut
            total, rows = None, 0
            out.pop(k, None)
        if total is None or rows < total:
            short.append((rows, total))
    if short:
        kept = min(r for r, _ in short)
        recorded = max((t for _, t in short if t is not None), default=None)
        of = f" of {recorded}" if recorded is not None else ""
        damage.append(f"{name}: {len(short)} of {len(keys)} arrays cut short (the shortest keeps {kept}{of} rows)")
    return out


def _read_attrs(f, name, damage, label=None):
    """The attributes of group `name` (None: the file's), one at a time, so that one unreadable
    attribute (its bytes cut off) costs only itself; each failure goes to `damage`."""
    out = {}
    try:
        attrs = (f if name is None else f[name]).attrs
        keys = list(attrs.keys())
    except Exception as err:
        damage.append(f"{name or 'file'} attributes ({err})")
        return out
    for k in keys:
        try:
            out[k] = attrs[k]
        except Exception as err:
            damage.append(f"{label or name + ' attribute'} {k!r} ({err})")
    return out
