"""Recordings for batch work: found in a directory, by a glob, or listed in a manifest.

A recording folder is what ``fmcwtrack simulate`` or ``fmcwtrack import`` writes: a
``detections.csv`` (or a raw ``capture.bin``/``*.pcap`` with one ``*.cfg``), with ``truth.csv``
and ``ego.csv`` beside it when there are any. A directory given as input that holds no recording
itself is searched below for recording folders. A file given directly is a recording of the kind
its name says (``.csv`` detections, ``.bin``/``.pcap`` raw capture, ``.mcap``).

A manifest lists recordings explicitly, as CSV (a header row with ``recording`` and any of
``cfg``, ``board``, ``ego``, ``truth``, ``tags``, ``kind``, ``name``; tags separated by spaces or
``;``) or as TOML (``[[recording]]`` tables with the same keys, ``tags`` a list). Relative paths
are relative to the manifest. ``kind`` is one of :data:`KINDS`; it defaults from the file name.
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import hashlib
import os
import tomllib

from ..errors import FmcwtrackError

#: What a recording holds, and so which commands run on it before ``track``.
KINDS = ("detections", "capture", "ti-pc3", "ti-tlv", "mcap")
MANIFEST_KEYS = ("recording", "name", "kind", "cfg", "board", "ego", "truth", "tags")
_CAPTURE_EXT = (".bin", ".pcap")


@dataclasses.dataclass(frozen=True)
class Recording:
    """One input to the chain, with what belongs to it. Paths are absolute."""

    name: str
    path: str
    kind: str = "detections"
    cfg: str | None = None
    board: str | None = None
    ego: str | None = None
    truth: str | None = None
    tags: tuple[str, ...] = ()

    def files(self) -> list[str]:
        return [p for p in (self.path, self.cfg, self.ego, self.truth) if p]

    def digest(self) -> str:
        """A content hash of every file of the recording and its kind/board: the resume key."""
        h = hashlib.sha256(f"{self.kind}\0{self.board or ''}\0".encode())
        for p in self.files():
            h.update(b"\0file\0")
            try:
                with open(p, "rb") as f:
                    while chunk := f.read(1 << 20):
                        h.update(chunk)
            except OSError as e:
                # Unreadable here: the task itself will report it; the key still differs per path.
                h.update(f"unreadable:{p}:{e.errno}".encode())
        return h.hexdigest()[:16]

    def as_row(self) -> dict:
        return {
            "recording": self.name,
            "path": self.path,
            "kind": self.kind,
            "tags": " ".join(self.tags),
        }


def _kind_of(path: str) -> str:
    low = path.lower()
    if low.endswith(".mcap"):
        return "mcap"
    if low.endswith(_CAPTURE_EXT):
        return "capture"
    return "detections"


def _beside(folder: str, name: str) -> str | None:
    p = os.path.join(folder, name)
    return p if os.path.isfile(p) else None


def _folder_recording(folder: str, name: str) -> Recording | None:
    """The recording a folder holds itself, or None."""
    det = _beside(folder, "detections.csv")
    cfgs = sorted(glob.glob(os.path.join(folder, "*.cfg")))
    truth, ego = _beside(folder, "truth.csv"), _beside(folder, "ego.csv")
    if det is not None:
        return Recording(name, det, "detections", None, None, ego, truth)
    caps = sorted(
        p for p in glob.glob(os.path.join(folder, "*")) if p.lower().endswith(_CAPTURE_EXT)
    )
    if caps:
        if len(cfgs) != 1:
            raise FmcwtrackError(
                f"{folder}: a raw capture needs exactly one .cfg beside it, found {len(cfgs)}"
            )
        return Recording(name, caps[0], "capture", cfgs[0], None, ego, truth)
    mcaps = sorted(glob.glob(os.path.join(folder, "*.mcap")))
    if mcaps:
        return Recording(name, mcaps[0], "mcap", None, None, ego, truth)
    return None


def _from_directory(root: str) -> list[Recording]:
    own = _folder_recording(root, os.path.basename(os.path.normpath(root)))
    if own is not None:
        return [own]
    found = []
    for folder, dirs, _files in os.walk(root):
        dirs.sort()
        if folder == root:
            continue
        rec = _folder_recording(folder, os.path.relpath(folder, root))
        if rec is not None:
            found.append(rec)
            dirs[:] = []  # a recording folder's sub-folders are its own outputs
    return found


def _from_file(path: str) -> Recording:
    kind = _kind_of(path)
    folder = os.path.dirname(path)
    cfg = None
    if kind == "capture":
        cfgs = sorted(glob.glob(os.path.join(folder, "*.cfg")))
        cfg = cfgs[0] if len(cfgs) == 1 else None
    name = os.path.splitext(os.path.basename(path))[0]
    if name in ("detections", "capture"):
        name = os.path.basename(folder) or name
    return Recording(
        name, path, kind, cfg, None, _beside(folder, "ego.csv"), _beside(folder, "truth.csv")
    )


def _manifest_rows(path: str) -> list[tuple[int, dict]]:
    if path.lower().endswith(".toml"):
        try:
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise FmcwtrackError(f"{path}: malformed TOML: {e}") from None
        unknown = sorted(set(data) - {"recording"})
        if unknown:
            raise FmcwtrackError(f"{path}: unknown table [{unknown[0]}] (expected [[recording]])")
        items = data.get("recording", [])
        if not isinstance(items, list):
            raise FmcwtrackError(f"{path}: 'recording' must be an array of tables [[recording]]")
        return [(i + 1, dict(item)) for i, item in enumerate(items)]
    with open(path, newline="", encoding="utf-8-sig") as f:
        reader = csv.DictReader(f)
        header = [h.strip().lower() for h in (reader.fieldnames or [])]
        if "recording" not in header:
            raise FmcwtrackError(f"{path}: line 1: a manifest needs a 'recording' column")
        bad = [h for h in header if h not in MANIFEST_KEYS]
        if bad:
            raise FmcwtrackError(
                f"{path}: line 1: unknown column '{bad[0]}' (known: {', '.join(MANIFEST_KEYS)})"
            )
        reader.fieldnames = header
        return [
            (i + 2, {k: v for k, v in row.items() if v not in (None, "")})
            for i, row in enumerate(reader)
        ]


def _tags(value, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        return tuple(t for t in value.replace(";", " ").split() if t)
    if isinstance(value, list) and all(isinstance(t, str) for t in value):
        return tuple(value)
    raise FmcwtrackError(f"{where}: tags must be a list of strings, got {value!r}")


def from_manifest(path: str) -> list[Recording]:
    base = os.path.dirname(os.path.abspath(path))
    out = []
    for line, row in _manifest_rows(path):
        where = (
            f"{path}: line {line}"
            if not path.lower().endswith(".toml")
            else f"{path}: recording {line}"
        )
        unknown = sorted(set(row) - set(MANIFEST_KEYS))
        if unknown:
            raise FmcwtrackError(
                f"{where}: unknown key '{unknown[0]}' (known: {', '.join(MANIFEST_KEYS)})"
            )
        if "recording" not in row:
            raise FmcwtrackError(f"{where}: no 'recording'")

        def absp(key, row=row, where=where):
            v = row.get(key)
            if v is None:
                return None
            if not isinstance(v, str):
                raise FmcwtrackError(f"{where}: {key} must be a path string, got {v!r}")
            return os.path.normpath(os.path.join(base, v))

        rec_path = absp("recording")
        if os.path.isdir(rec_path):
            rec = _folder_recording(rec_path, row.get("name") or os.path.basename(rec_path))
            if rec is None:
                raise FmcwtrackError(f"{where}: {rec_path}: no recording in this folder")
        else:
            rec = _from_file(rec_path)
        kind = row.get("kind", rec.kind)
        if kind not in KINDS:
            raise FmcwtrackError(f"{where}: kind must be one of {', '.join(KINDS)}, got {kind!r}")
        rec = dataclasses.replace(
            rec,
            name=row.get("name") or rec.name,
            kind=kind,
            cfg=absp("cfg") or rec.cfg,
            board=row.get("board") or None,
            ego=absp("ego") or rec.ego,
            truth=absp("truth") or rec.truth,
            tags=_tags(row.get("tags"), where),
        )
        if rec.kind == "capture" and rec.cfg is None:
            raise FmcwtrackError(f"{where}: a raw capture needs a cfg")
        out.append(rec)
    return out


def is_manifest(path: str) -> bool:
    low = path.lower()
    if low.endswith(".toml"):
        return True
    if low.endswith(".csv") and os.path.isfile(path):
        with open(path, encoding="utf-8-sig", errors="replace") as f:
            first = f.readline().strip().lower()
        return first.split(",")[0].strip() == "recording"
    return False


def discover(inputs: list[str]) -> list[Recording]:
    """Every recording named by ``inputs`` (directories, globs, files, manifests), in order.

    Names must be unique: they key the output files. An input that matches nothing is an error.
    """
    recs: list[Recording] = []
    for item in inputs:
        paths = sorted(glob.glob(item)) if glob.has_magic(item) else [item]
        if not paths:
            raise FmcwtrackError(f"{item}: no file matches this pattern")
        for p in paths:
            ap = os.path.abspath(p)
            if os.path.isdir(ap):
                found = _from_directory(ap)
                if not found:
                    raise FmcwtrackError(f"{p}: no recording in this folder or below it")
                recs.extend(found)
            elif not os.path.exists(ap):
                raise FmcwtrackError(f"{p}: no such file or directory")
            elif is_manifest(ap):
                recs.extend(from_manifest(ap))
            else:
                recs.append(_from_file(ap))
    seen: dict[str, Recording] = {}
    for r in recs:
        if r.name in seen and seen[r.name].path != r.path:
            raise FmcwtrackError(
                f"two recordings are both named '{r.name}' ({seen[r.name].path}, {r.path}): "
                "give them names in a manifest"
            )
        seen[r.name] = r
    return list({r.name: r for r in recs}.values())


def with_tag(recs: list[Recording], tag: str) -> list[Recording]:
    return [r for r in recs if tag in r.tags]


def write_manifest(folder: str, rows: list[dict]) -> str:
    """Writes ``folder/manifest.csv`` (atomically) from rows with the keys ``recording`` (a path
    relative to ``folder``), ``name`` and ``tags`` (space-separated); returns its path."""
    from ..io.atomic import atomic_write

    path = os.path.join(folder, "manifest.csv")
    with atomic_write(path) as f:
        w = csv.DictWriter(f, fieldnames=["recording", "name", "tags"], lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return path
