"""The bundled example point sets of the demo (``fairspline/data``) and the arch family behind
``arch*.*`` and Table 1."""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError

__all__ = ["EXAMPLES", "INCONSISTENCY", "PAPER_SECTION5", "arch_points", "copy_data", "data_path", "inconsistent_gradients",
           "load_points"]

#: Bundled point sets, by name.
EXAMPLES = (
    "logspiral.csv",
    "fillet7.csv",
    "fillet7_wide.csv",
    "fillet5.csv",
    "arch3.csv",
    "arch5.csv",
    "arch6.json",
    "scurve.csv",
    "closed_profile.csv",
    "e387.dat",
    "glyph_S.txt",
    "helix.csv",
)
#: The paper's §5 figures for its Fig. 10(c) (six points with gradients): max and mean
#: position difference, max and mean direction difference [degrees], perimeter.
PAPER_SECTION5 = {
    "points_with_gradients": 6,
    "max_position_error": 0.27094321,
    "mean_position_error": 0.1080901,
    "max_direction_error_deg": 0.02813751,
    "mean_direction_error_deg": 0.01291814,
    "perimeter": 244.398140,
}
#: Table 1's inconsistent gradients: the arch's exact gradients with their magnitudes
#: alternately 10 % too long and too short (directions exact), which no quintic can honour
#: together with the points once the system is overdetermined.
INCONSISTENCY = 0.10


def data_path(name: str) -> Path:
    """Path of a bundled example file (see :data:`EXAMPLES`).

    Examples
    --------
    >>> data_path("logspiral.csv").name
    'logspiral.csv'
    """
    if name not in EXAMPLES:
        raise InvalidInputError(f"name must be one of {', '.join(EXAMPLES)}; got {name!r}")
    return Path(str(resources.files("fairspline") / "data" / name))


def copy_data(out_dir: str | os.PathLike, *, force: bool = False) -> list[Path]:
    """Copy every bundled example point set (:data:`EXAMPLES`) into ``out_dir`` (``fairspline
    demo --data DIR``), so that the examples of ``fairspline COMMAND --help`` run as printed.

    ``out_dir`` must exist.  A file already there with the same content is left alone (a second
    run changes nothing); a different file of the same name is replaced only with ``force``,
    and nothing is written when one is in the way.  Returns the paths, written or already there.
    """
    from ..io import atomic_write, check_overwrite

    out = Path(out_dir)
    if not out.is_dir():
        raise InvalidInputError(f"--data must be an existing directory; got {str(out)!r}")
    todo = []
    for name in EXAMPLES:  # check every name first: all or nothing
        data = data_path(name).read_bytes()
        target = out / name
        if target.is_file() and target.read_bytes() == data:
            continue
        check_overwrite(target, force)
        todo.append((target, data))
    for target, data in todo:
        atomic_write(target, data, force=force)
    return [out / name for name in EXAMPLES]


def load_points(name: str) -> Any:
    """The :class:`~fairspline.io.PointSet` of a bundled example.

    Examples
    --------
    >>> ps = load_points("fillet7.csv")
    >>> len(ps.points), sorted(ps.gradient_dict)
    (7, [0, 2, 4, 6])
    """
    from ..io import read_points

    return read_points(data_path(name))


def arch_points(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and exact gradients of the bundled arch, the lower part of an ellipse traversed
    left to right (counter-clockwise, so kappa > 0):

    R(θ) = (100 + 110 cos θ, 60 + 60 sin θ),  θ_i = 200° + i Δθ,  Δθ = 140° / (m − 1),

    with gradients dR/dt = Δθ (−110 sin θ, 60 cos θ) for the uniform parameter t = i.  Its
    radius of curvature is smallest at the ends and largest in the middle.  The family
    behind ``arch*.*`` and Table 1.

    Examples
    --------
    >>> P, d = arch_points(3)
    >>> P[1].round(3).tolist(), abs(d[1]).round(3).tolist()
    ([100.0, 0.0], [134.39, 0.0])
    """
    th0, th1 = np.radians(200.0), np.radians(340.0)
    dth = (th1 - th0) / (m - 1)
    th = th0 + dth * np.arange(m)
    P = np.c_[100 + 110 * np.cos(th), 60 + 60 * np.sin(th)]
    d = dth * np.c_[-110 * np.sin(th), 60 * np.cos(th)]
    return P, d


def inconsistent_gradients(m: int, amount: float = INCONSISTENCY) -> np.ndarray:
    """The arch's gradients (:func:`arch_points`) with magnitudes alternately ``1 + amount``
    and ``1 - amount`` times the exact ones: directions exact, lengths no curve through the
    points can have (Table 1's inconsistent column).

    Examples
    --------
    >>> d = inconsistent_gradients(3)
    >>> (np.linalg.norm(d, axis=1) / np.linalg.norm(arch_points(3)[1], axis=1)).round(2).tolist()
    [1.1, 0.9, 1.1]
    """
    d = arch_points(m)[1]
    return d * (1.0 + amount * (-1.0) ** np.arange(m))[:, None]
