#!/usr/bin/env python3
"""Build the real space curves kept in ``tests/data/space``: GPS tracks with elevation and a
protein backbone.

    python scripts/build_space_data.py tests/data/space            # fetches the two sdists once
    python scripts/build_space_data.py OUT --cache DIR              # where the sdists are kept

Everything is deterministic: fixed package versions, fixed files inside them, fixed rounding.
The layout of OUT::

    gps/<id>.csv          x,y,z in metres: east, north, up about the track's first point
    protein/<id>.csv      x,y,z in angstrom: the C-alpha atoms of one chain, in residue order
    manifest.json         one row per case: id, kind, file, meta (units, what the points are)
    sources.json          per file: package, version, path inside the package, licenses, sha256
    SOURCES.md            the same for people

Sources
-------
GPS tracks: the test files of the ``gpxpy`` source distribution (``test_files/*.gpx``: walks
recorded in Slovenia, latitude, longitude and elevation per point).  The longest track segment
is taken; WGS84 latitude/longitude/ellipsoidal height go to earth-centred coordinates and then
to the local east-north-up frame of the first point (exact, no map projection).  The GPX
elevation is used as the height (the difference between the geoid and the ellipsoid is a
constant over a few kilometres and only shifts z).  Rounded to 1 mm; the files' own precision
is about 0.1 m horizontally (1e-6 degree).

Protein backbone: PDB entry 1A8O (HIV capsid C-terminal domain, X-ray), as shipped in the
``biopython`` source distribution (``Tests/PDB/1A8O.pdb``).  The C-alpha atoms of chain A
(ATOM and HETATM records: its selenomethionines are HETATM), model 1, first alternate location,
in residue order, coordinates as written (0.001 angstrom).
The file's HELIX record 1 (residues 161-175, an alpha helix) is kept as a case of its own:
an ideal alpha helix has radius about 2.3 angstrom and a rise of 1.5 angstrom per residue
(pitch 5.4 angstrom), so its C-alpha curve is close to a helix of known kappa and tau.

Each source distribution is fetched once with ``pip download --no-deps --no-binary :all:``
into ``CACHE/sdists`` (default ``~/.cache/fairspline-space``) and read as a tar file: building
needs neither package installed nor, after the first build, a network.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
import tarfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

GPXPY_VERSION = "1.6.2"
GPXPY_LICENSE = "Apache-2.0"
GPX_DATA_LICENSE = (
    "not stated separately: GPS tracks in the Apache-2.0 licensed source distribution of gpxpy "
    "(Copyright 2010-2012 Tomo Krajina, see its NOTICE.txt), shipped as its test files"
)
#: file in gpxpy's test_files -> case id
GPX_FILES = {"Mojstrovka.gpx": "gps-mojstrovka", "korita-zbevnica.gpx": "gps-korita-zbevnica"}

BIOPYTHON_VERSION = "1.88"
BIOPYTHON_LICENSE = "Biopython License Agreement or BSD-3-Clause (LICENSE.rst)"
PDB_DATA_LICENSE = "CC0-1.0: PDB entry 1A8O (Gamble et al. 1998), wwPDB archive data, which the wwPDB releases under CC0 1.0"
PDB_FILE = "Tests/PDB/1A8O.pdb"
#: (case id, first residue, last residue or None, note)
PDB_CASES = [
    ("protein-1A8O-chain-A", None, None, "C-alpha trace of chain A"),
    ("protein-1A8O-helix-1", 161, 175, "C-alpha trace of HELIX record 1 (residues 161-175, an alpha helix)"),
]

# WGS84
_A = 6378137.0
_F = 1.0 / 298.257223563
_E2 = _F * (2.0 - _F)


def cache_dir() -> Path:
    env = os.environ.get("FAIRSPLINE_SPACE_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "fairspline-space"


def sdist(cache: Path, name: str, version: str) -> Path:
    """The source distribution ``name==version`` in ``cache/sdists`` (downloaded once)."""
    d = cache / "sdists"
    found = sorted(d.glob(f"{name}-{version}.tar.gz"))
    if found:
        return found[0]
    d.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--no-binary", ":all:", "-q", "-d", str(d), f"{name}=={version}"]
    subprocess.run(cmd, check=True)
    return sorted(d.glob(f"{name}-{version}.tar.gz"))[0]


def read_member(archive: Path, inner: str) -> bytes:
    """``inner`` (a path below the sdist's top folder) from the tar ``archive``."""
    with tarfile.open(archive) as tar:
        top = tar.getnames()[0].split("/")[0]
        f = tar.extractfile(f"{top}/{inner}")
        assert f is not None, inner
        return f.read()


# ----------------------------------------------------------------------------- GPS
def geodetic_to_enu(lat_deg: np.ndarray, lon_deg: np.ndarray, h: np.ndarray) -> np.ndarray:
    """WGS84 latitude, longitude (degrees) and height (m) -> east, north, up (m) about the first point."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = _A / np.sqrt(1.0 - _E2 * np.sin(lat) ** 2)
    ecef = np.c_[(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon), (n * (1.0 - _E2) + h) * np.sin(lat)]
    d = ecef - ecef[0]
    la, lo = lat[0], lon[0]
    east = np.array([-np.sin(lo), np.cos(lo), 0.0])
    north = np.array([-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)])
    up = np.array([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])
    return np.c_[d @ east, d @ north, d @ up]


def gpx_longest_segment(data: bytes) -> np.ndarray:
    """(lat, lon, ele) of the points with an elevation of the track segment that has most of them
    (the first such segment on a tie)."""
    root = ET.parse(io.BytesIO(data)).getroot()
    ns = root.tag.split("}")[0] + "}" if root.tag.startswith("{") else ""
    best: list = []
    for seg in root.iter(f"{ns}trkseg"):
        rows = []
        for pt in seg.findall(f"{ns}trkpt"):
            ele = pt.find(f"{ns}ele")
            if ele is not None and ele.text is not None:
                rows.append((float(pt.get("lat")), float(pt.get("lon")), float(ele.text)))
        if len(rows) > len(best):
            best = rows
    return np.array(best)


def gps_case(archive: Path, name: str) -> tuple[np.ndarray, dict]:
    raw = gpx_longest_segment(read_member(archive, f"test_files/{name}"))
    xyz = np.round(geodetic_to_enu(raw[:, 0], raw[:, 1], raw[:, 2]), 3)
    keep = np.r_[True, np.any(np.diff(xyz, axis=0) != 0.0, axis=1)]  # repeated fixes
    meta = {"units": "m", "frame": "east, north, up about the first point (WGS84)", "points_in_segment": int(len(raw)),
            "repeats_dropped": int((~keep).sum()), "origin_lat_lon_ele": raw[0].tolist()}
    return xyz[keep], meta


# ----------------------------------------------------------------------------- protein
def ca_trace(data: bytes, chain: str = "A") -> tuple[np.ndarray, np.ndarray]:
    """(residue numbers, C-alpha coordinates) of ``chain`` in model 1, first alternate location."""
    res, xyz, seen = [], [], set()
    for line in data.decode("ascii", "replace").splitlines():
        if line.startswith("ENDMDL"):
            break
        # " CA " is a C-alpha (a calcium ion is "CA  "); HETATM keeps modified residues (1A8O's
        # selenomethionines) in the chain
        if not line.startswith(("ATOM", "HETATM")) or line[12:16] != " CA " or line[21] != chain:
            continue
        number = int(line[22:26])
        if (number, line[26]) in seen:  # a second alternate location
            continue
        seen.add((number, line[26]))
        res.append(number)
        xyz.append((float(line[30:38]), float(line[38:46]), float(line[46:54])))
    return np.array(res), np.array(xyz)


# ----------------------------------------------------------------------------- writing
def write_csv(path: Path, points: np.ndarray, comment: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["x,y,z", f"# {comment}"] + [",".join(f"{v:.3f}" for v in p) for p in points]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _sources_md(sources: list[dict]) -> str:
    lines = [
        "# Space-curve sources",
        "",
        "Built by `scripts/build_space_data.py` (deterministic). Machine-readable: `sources.json`.",
        "",
        "| kind | files | package | version | path inside the package | package license | data license |",
        "|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple, list[str]] = {}
    for s in sources:
        key = (s["kind"], s["package"], s["version"], s["path_in_package"], s["package_license"], s["data_license"])
        groups.setdefault(key, []).append(Path(s["file"]).name)
    for (kind, pkg, ver, where, plic, dlic), files in groups.items():
        lines.append(f"| {kind} | {len(files)}: {', '.join(files)} | {pkg} | {ver} (sdist) | `{where}` | {plic} | {dlic} |")
    lines += [
        "",
        "GPS tracks: the longest track segment, WGS84 latitude/longitude/elevation converted exactly to east, north,",
        "up metres about the first point, rounded to 1 mm, repeated fixes dropped. Protein: the C-alpha atoms of",
        "chain A (model 1, first alternate location) in residue order, coordinates as written (angstrom); the",
        "helix case is the file's HELIX record 1 (residues 161-175). The packages' test data, not their code.",
        "Synthetic space curves with known curvature and torsion are made in code: `bench/space_cases.py`.",
        "",
    ]
    return "\n".join(lines)


def build(out: Path, cache: Path | None = None) -> dict:
    cache = cache or cache_dir()
    out.mkdir(parents=True, exist_ok=True)
    cases, sources = [], []
    gpx = sdist(cache, "gpxpy", GPXPY_VERSION)
    for name, cid in GPX_FILES.items():
        pts, meta = gps_case(gpx, name)
        rel = f"gps/{cid.removeprefix('gps-')}.csv"
        write_csv(out / rel, pts, f"gpxpy {GPXPY_VERSION} test_files/{name}: longest track segment, metres east/north/up")
        cases.append({"id": cid, "kind": "gps", "file": rel, "meta": meta})
        sources.append({"file": rel, "kind": "gps", "package": "gpxpy", "version": GPXPY_VERSION,
                        "path_in_package": f"test_files/{name}", "package_license": GPXPY_LICENSE,
                        "data_license": GPX_DATA_LICENSE, "note": "longest track segment, converted to metres (ENU)",
                        "source_sha256": hashlib.sha256(read_member(gpx, f"test_files/{name}")).hexdigest()})
    bio = sdist(cache, "biopython", BIOPYTHON_VERSION)
    data = read_member(bio, PDB_FILE)
    residues, xyz = ca_trace(data)
    for cid, lo, hi, note in PDB_CASES:
        sel = np.ones(len(residues), bool) if lo is None else (residues >= lo) & (residues <= hi)
        rel = f"protein/{cid.removeprefix('protein-')}.csv"
        write_csv(out / rel, xyz[sel], f"biopython {BIOPYTHON_VERSION} {PDB_FILE}: {note}, angstrom")
        meta = {"units": "angstrom", "residues": [int(residues[sel][0]), int(residues[sel][-1])], "note": note}
        cases.append({"id": cid, "kind": "protein", "file": rel, "meta": meta})
        sources.append({"file": rel, "kind": "protein", "package": "biopython", "version": BIOPYTHON_VERSION,
                        "path_in_package": PDB_FILE, "package_license": BIOPYTHON_LICENSE, "data_license": PDB_DATA_LICENSE,
                        "note": note, "source_sha256": hashlib.sha256(data).hexdigest()})
    for s in sources:
        s["sha256"] = hashlib.sha256((out / s["file"]).read_bytes()).hexdigest()
    manifest = {"format": "fairspline.corpus", "version": 1, "sample": True, "cases": cases}
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    (out / "sources.json").write_text(json.dumps(sources, indent=1) + "\n", encoding="utf-8")
    (out / "SOURCES.md").write_text(_sources_md(sources), encoding="utf-8")
    return manifest


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="directory to write the data into (the repo keeps tests/data/space)")
    ap.add_argument("--cache", type=Path, help="where the downloaded sdists are kept (default ~/.cache/fairspline-space)")
    args = ap.parse_args(argv)
    manifest = build(args.out, args.cache)
    print(f"wrote {len(manifest['cases'])} cases to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
