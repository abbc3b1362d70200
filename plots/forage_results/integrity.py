"""The integrity of a run directory: a run counts only when its files check out.

The manifest's integrity key (schema.json's "integrity_key", "files") maps every file the
run wrote to {"bytes": its size, "sha256": its hash}. A run is trusted when that map lists
at least the files the analysis needs (eval.csv, for a run with evaluation episodes; an
external run -- a manifest with "external", written by forage_env.evaluate -- every file of
schema.json's "external_run_files", as forage's own check asks), every listed file is a
regular file of the listed size and sha256, and no file the reader would open (schema.json's
external run files for an external run, then its run and trace files) lies in the directory
unlisted.

Nothing is opened for reading before os.stat says it is a regular file: a FIFO, a device,
a socket or a directory in a file's place is refused unopened (so nothing hangs), and a
file opened is checked again on its descriptor (fstat) in case it was replaced between the
two. Sizes are compared before a byte is read; hashes are streamed in CHUNK-byte pieces,
never a whole file at once. read_bytes is how a parser gets a run's file: the bytes it
returns are the bytes it hashed and compared with the manifest, so what is parsed is what
was checked (a file changed after its run was checked is a ResultsError, not new data).
"""

import hashlib
import json
import os
import re
import stat

from . import schema
from .errors import ResultsError

CHUNK = 1 << 20  # bytes read (and hashed) at a time
_SHA256 = re.compile(r"^[0-9a-fA-F]{64}$")
_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)


class NotRegular(OSError):
    """A path that exists but is not a regular file; str() says what it is."""


def kind(mode):
    """What a file of this st_mode is, in words ("a FIFO", "a directory", ...)."""
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def open_regular(path):
    """(a binary file object, its size) of a regular file, opened for reading only after
    os.stat says it is one (symlinks followed). Raises FileNotFoundError when it does not
    exist, NotRegular when it is anything but a regular file, OSError otherwise."""
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise NotRegular("%s, not a regular file" % kind(st.st_mode))
    # O_NONBLOCK: should a FIFO have been put in its place since the stat, the open does
    # not wait for a writer, and the fstat below refuses it.
    fd = os.open(path, _OPEN_FLAGS)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotRegular("%s, not a regular file" % kind(st.st_mode))
        return os.fdopen(fd, "rb", buffering=0), st.st_size
    except BaseException:
        os.close(fd)
        raise


def _stream(f, limit, keep):
    """(sha256 hex, bytes read, [the pieces] when keep) of f, read in CHUNK pieces up to
    one byte past limit (enough to tell a file that grew), or to its end (limit None)."""
    h = hashlib.sha256()
    n, parts = 0, []
    while limit is None or n <= limit:
        b = f.read(CHUNK if limit is None else min(CHUNK, limit + 1 - n))
        if not b:
            break
        h.update(b)
        n += len(b)
        if keep:
            parts.append(b)
    return h.hexdigest(), n, parts


def entry_problem(name, entry):
    """Why one item of the manifest's files map is not a file name with its size and
    sha256, or None."""
    if (not isinstance(name, str) or not name or name in (".", "..") or "/" in name
            or "\\" in name or "\0" in name):
        return "manifest lists %r, not a file name of the run directory" % (name,)
    if not isinstance(entry, dict):
        return "%s: its manifest entry is not {\"bytes\", \"sha256\"}" % name
    size, sha = entry.get("bytes"), entry.get("sha256")
    if isinstance(size, bool) or not isinstance(size, int) or size < 0:
        return "%s: its manifest entry's bytes %r is not a size" % (name, size)
    if not isinstance(sha, str) or not _SHA256.match(sha):
        return "%s: its manifest entry's sha256 %r is not a sha256" % (name, sha)
    return None


def _size_problem(path, size):
    """Why the file at path cannot be the listed one by what os.stat says, or None."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return "missing"
    except OSError as e:
        return "cannot be read (%s)" % (e.strerror or e)
    if not stat.S_ISREG(st.st_mode):
        return "%s, not a regular file" % kind(st.st_mode)
    if st.st_size != size:
        return "%d bytes, the manifest says %d" % (st.st_size, size)
    return None


def file_problem(path, entry):
    """Why a file is not the one its manifest entry ({"bytes", "sha256"}) describes, or
    None: missing, not a regular file, another size (compared first, from os.stat), or
    another sha256 (streamed)."""
    why = _size_problem(path, entry["bytes"])
    if why:
        return why
    try:
        f, size = open_regular(path)
    except FileNotFoundError:
        return "missing"
    except OSError as e:
        return str(e) if isinstance(e, NotRegular) else "cannot be read (%s)" % (e.strerror or e)
    with f:
        if size != entry["bytes"]:
            return "%d bytes, the manifest says %d" % (size, entry["bytes"])
        digest, n, _ = _stream(f, size, keep=False)
    if n != size:
        return "changed while it was read"
    if digest != entry["sha256"].lower():
        return "sha256 differs from the manifest"
    return None


def _eval_episodes(m):
    cfg = m.get("config")
    run = cfg.get("run") if isinstance(cfg, dict) else None
    v = m.get("eval_episodes")
    if v is None and isinstance(run, dict):
        v = run.get("eval_episodes")
    try:
        return int(v or 0)
    except (TypeError, ValueError):
        return 1  # not a count: the run must at least list its eval.csv


EXTERNAL = "external"  # the manifest key of a run forage_env.evaluate wrote (provenance)


def is_external(m):
    """Whether a parsed manifest is an external run's: a team trained outside forage and
    played by forage_env.evaluate on a cell's evaluation worlds (its manifest's "external"
    is there and not null, as forage's own reader takes it)."""
    return isinstance(m, dict) and m.get(EXTERNAL) is not None


def needed(m):
    """The files a complete run must list for the analysis to use it: eval.csv when it has
    evaluation episodes; an external run every file of schema.json's "external_run_files"
    (as forage's own check asks)."""
    from .csvfile import EVAL
    out = [EVAL] if _eval_episodes(m) > 0 else []
    if is_external(m):
        out += [f for f in schema.SCHEMA.external_run_files if f not in out]
    return out


def run_problem(run_dir, m):
    """Why the run directory's files do not check out against its parsed manifest m, or
    None when the run can be trusted. The reasons name the file ("eval.csv: sha256 differs
    from the manifest") or the manifest ("manifest lists no files")."""
    key = schema.SCHEMA.integrity_key
    files = m.get(key)
    if files is None or (isinstance(files, (dict, list)) and not files):
        return "manifest lists no files"
    if not isinstance(files, dict):
        return "manifest's %s is not a map of file names to sizes and hashes" % key
    names = sorted(files)
    for name in names:
        why = entry_problem(name, files[name])
        if why:
            return why
    for name in needed(m):
        if name not in files:
            return "manifest does not list %s" % name
    s = schema.SCHEMA
    # Every file the reader may open, whichever files the run must list (an external run's
    # train.csv there unlisted would be refused when read: it is refused here).
    opened = list(s.external_run_files if is_external(m) else s.run_files)
    opened += [f for f in list(s.run_files) + list(s.trace_files) if f not in opened]
    for name in opened:
        if name not in files and os.path.lexists(os.path.join(run_dir, name)):
            return "%s is not in the manifest's files" % name
    # Sizes first, every file (cheap), then the hashes.
    for name in names:
        why = _size_problem(os.path.join(run_dir, name), files[name]["bytes"])
        if why:
            return "%s: %s" % (name, why)
    for name in names:
        why = file_problem(os.path.join(run_dir, name), files[name])
        if why:
            return "%s: %s" % (name, why)
    return None


def read_bytes(path, entry=None):
    """The bytes of a regular file, None when it does not exist. With entry (its
    manifest's {"bytes", "sha256"}) the size is compared before reading and the sha256 of
    the bytes read after: the bytes returned are the bytes checked. Anything else (not a
    regular file, unreadable, not as its entry says) raises ResultsError naming path."""
    try:
        f, size = open_regular(path)
    except FileNotFoundError:
        if entry is not None:
            raise ResultsError("%s: missing, though its manifest lists it" % path) from None
        return None
    except NotRegular as e:
        raise ResultsError("%s: %s" % (path, e)) from None
    except OSError as e:
        raise ResultsError("%s: cannot be read (%s)" % (path, e.strerror or e)) from None
    with f:
        if entry is not None and size != entry["bytes"]:
            raise ResultsError("%s: %d bytes, the manifest says %d" % (path, size, entry["bytes"]))
        try:
            digest, n, parts = _stream(f, None if entry is None else size, keep=True)
        except OSError as e:
            raise ResultsError("%s: cannot be read (%s)" % (path, e.strerror or e)) from None
    if entry is not None:
        if n != size:
            raise ResultsError("%s: changed while it was read" % path)
        if digest != entry["sha256"].lower():
            raise ResultsError("%s: sha256 differs from the manifest" % path)
    return b"".join(parts)


def read_listed(path, files):
    """The bytes of a run's file, checked against files (its manifest's files map): None
    when the file is neither listed nor there; ResultsError when it is there unlisted, or
    listed and not as listed (read_bytes). files None (no map to check against): the
    bytes as they are."""
    if files is None:
        return read_bytes(path)
    entry = files.get(os.path.basename(path))
    if entry is None:
        if os.path.lexists(path):
            raise ResultsError("%s: not in its manifest's files, not read" % path)
        return None
    if entry_problem(os.path.basename(path), entry):
        raise ResultsError("%s: %s" % (path, entry_problem(os.path.basename(path), entry)))
    return read_bytes(path, entry)


def files_of(manifest_):
    """The parsed manifest's files map, or None when it has none (or not a map)."""
    files = manifest_.get(schema.SCHEMA.integrity_key) if isinstance(manifest_, dict) else None
    return files if isinstance(files, dict) else None


def files_beside(path):
    """The files map of the manifest beside path (a run directory's), None when it has no
    files map; ResultsError when the manifest cannot be read."""
    mpath = os.path.join(os.path.dirname(path), schema.SCHEMA.manifest)
    data = read_bytes(mpath)
    if data is None:
        return None
    try:
        m = json.loads(data.decode("utf-8"))
    except ValueError as e:
        raise ResultsError("%s: unreadable manifest (%s)" % (mpath, e)) from None
    return files_of(m)
