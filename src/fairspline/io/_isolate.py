"""Untrusted CAD files (STEP, IGES, 3dm) are read in a child process with time and memory limits.

OpenCASCADE and openNURBS are C++ libraries: a hostile or damaged file can crash them
(a segmentation fault takes the whole process with it) or make them loop while allocating
without bound.  :func:`read_isolated` therefore runs the format's reader in a fresh Python
process (``python -m fairspline.io._isolate``), which

- limits its address space with ``resource.setrlimit(RLIMIT_AS)`` (:data:`MEMORY_LIMIT`),
  its CPU time with ``RLIMIT_CPU`` and writes no core file;
- is killed, with its whole process group, when it runs longer than :data:`TIME_LIMIT`
  seconds of wall-clock time;
- sends the curve (or, for :func:`fairspline.io.read_curves`, every curve of the file) back as
  ``fairspline.curve`` documents (bit-identical: 17 digits), or the reader's own error (class
  and message) on standard output.

A crash, a timeout or an exhausted memory limit becomes a :class:`~fairspline.errors.FormatError`
naming the file: ``<file>: could not be read: the reader crashed (SIGSEGV)`` / ``... ran out of
time (limit 20 s)`` / ``... ran out of memory (limit 2048 MB)``.  The caller's process is never
at risk.  The cost for a good file is one interpreter start plus the import of the CAD
library in the child (measured by ``bench/bench_isolate.py``).

Internal to :mod:`fairspline.io`: :func:`fairspline.io.read_curve` and
:func:`fairspline.io.read_curves` call it (shared for that use, documented here).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from typing import Any

from ..errors import FairsplineError, FormatError, InvalidInputError, MissingDependencyError

__all__ = ["ISOLATED_FORMATS", "TIME_LIMIT", "MEMORY_LIMIT", "read_isolated", "limits"]

#: Formats whose readers are native code and run in the child process.
ISOLATED_FORMATS = ("step", "iges", "3dm")

#: Wall-clock seconds a child reader may take.  A good curve file takes well under one second
#: (the child's start and the CAD library's import included); 20 s leaves room for a loaded
#: machine and for files of many curves, and keeps a command that refuses a hanging file (2 %
#: of mutated 3dm files hang openNURBS, ``scripts/attack_hunt.py``) within 30 s in all.
TIME_LIMIT = 20.0

#: Bytes of address space a child reader may map: 2 GiB (OpenCASCADE's libraries map about
#: 600 MB of virtual memory before reading anything; the curve files fairspline reads need
#: a few megabytes on top).
MEMORY_LIMIT = 2 * 1024**3


class _Limits:
    """The limits in force (the command line's ``--read-timeout`` changes ``time``)."""

    def __init__(self) -> None:
        self.time = TIME_LIMIT
        self.memory = MEMORY_LIMIT


#: The limits :func:`read_isolated` applies; tests and the command line may change them.
limits = _Limits()

_ERRORS: dict[str, type[FairsplineError]] = {
    "FormatError": FormatError,
    "InvalidInputError": InvalidInputError,
    "MissingDependencyError": MissingDependencyError,
}


def _child_limits(memory: int, seconds: float) -> None:  # pragma: no cover - runs in the child
    """Limit the child itself, before the CAD library is imported (no preexec_fn: the server has threads)."""
    import resource

    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    cpu = int(seconds) + 2
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))


def read_isolated(
    fmt: str,
    path: str | os.PathLike,
    *,
    index: int | None = None,
    name: str | None = None,
    time_limit: float | None = None,
    memory_limit: int | None = None,
    every: bool = False,
) -> Any:
    """Read a curve of format ``fmt`` from ``path`` in a child process; returns a :class:`BSpline`.

    ``every=True``: every curve of the file, from one read in one child (the format module's
    ``read_all``), as a list; the limits apply to that one read.

    Parameters
    ----------
    fmt : {"step", "iges", "3dm"}
    path : str or path-like
        Named in every error message.
    index, name
        As for :func:`fairspline.io.read_curve`.
    time_limit : float, optional
        Wall-clock seconds; default ``limits.time`` (:data:`TIME_LIMIT`).
    memory_limit : int, optional
        Bytes of address space; default ``limits.memory`` (:data:`MEMORY_LIMIT`).

    Raises
    ------
    FormatError
        The reader's own error, or "could not be read: the reader crashed / ran out of time /
        ran out of memory".
    """
    from .json_ import curve_from_dict

    seconds = limits.time if time_limit is None else float(time_limit)
    memory = limits.memory if memory_limit is None else int(memory_limit)
    request = json.dumps({"format": fmt, "path": os.path.abspath(path), "index": index, "name": name,
                          "memory": memory, "seconds": seconds, "every": bool(every)})
    env = dict(os.environ)
    # the child imports this very fairspline, wherever it was imported from
    package_root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = os.pathsep.join([package_root, *filter(None, [env.get("PYTHONPATH")])])
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "fairspline.io._isolate"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
            cwd=package_root,
            start_new_session=True,  # its own process group: a timeout kills everything it started
        )
    except OSError as exc:  # pragma: no cover - fork refused (process limit)
        raise FormatError(f"could not be read: the reader process could not start ({exc.strerror})", path=path) from exc
    try:
        out, err = proc.communicate(request.encode("utf-8"), timeout=seconds)
    except subprocess.TimeoutExpired:
        _kill(proc)
        raise FormatError(f"could not be read: the reader ran out of time (limit {seconds:g} s)", path=path) from None
    except BaseException:
        _kill(proc)
        raise
    code = proc.returncode
    if code == 0:
        try:
            answer = json.loads(out.decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            answer = None
        if isinstance(answer, dict) and "curve" in answer:
            return curve_from_dict(answer["curve"], path=path)
        if isinstance(answer, dict) and isinstance(answer.get("curves"), list):
            return [curve_from_dict(doc, path=path) for doc in answer["curves"]]
        if isinstance(answer, dict) and "error" in answer:
            cls = _ERRORS.get(str(answer.get("class")), FormatError)
            message = str(answer["error"])
            if cls is FormatError:
                raise FormatError(message, path=path, field=answer.get("field"))
            raise cls(message)
    if code == 3 or b"MemoryError" in err or b"bad_alloc" in err:
        raise FormatError(f"could not be read: the reader ran out of memory (limit {memory // 2**20} MB)", path=path)
    if code is not None and code < 0:
        sig = -code
        if sig in (signal.SIGXCPU, signal.SIGKILL):
            raise FormatError(f"could not be read: the reader ran out of time (limit {seconds:g} s)", path=path)
        raise FormatError(f"could not be read: the reader crashed ({_signal_name(sig)})", path=path)
    raise FormatError(f"could not be read: the reader crashed (exit status {code})", path=path)


def _signal_name(sig: int) -> str:
    try:
        return signal.Signals(sig).name
    except ValueError:  # pragma: no cover
        return f"signal {sig}"


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):  # pragma: no cover - already gone
        pass
    proc.kill()
    proc.communicate()


def _child_main() -> int:  # pragma: no cover - runs in the child (tested through read_isolated)
    """Read one request from stdin, answer on stdout: ``{"curve": doc}`` or ``{"error": ..., "class": ...}``."""
    request = json.loads(sys.stdin.read())
    _child_limits(int(request["memory"]), float(request["seconds"]))
    # Logging or printing by the CAD library must not reach the JSON answer on stdout.
    real_stdout = os.dup(1)
    os.dup2(2, 1)
    try:
        from ._formats import format_module
        from .json_ import curve_to_dict

        module = format_module(request["format"])
        answer: dict[str, Any]
        if request.get("every"):
            answer = {"curves": [curve_to_dict(c) for c in module.read_all(request["path"])]}
        else:
            curve = module.read(request["path"], index=request["index"], name=request["name"])
            answer = {"curve": curve_to_dict(curve)}
    except MemoryError:
        return 3
    except FairsplineError as exc:
        text = str(exc)
        prefix = f"{request['path']}: "
        answer = {
            "error": text[len(prefix):] if text.startswith(prefix) else text,
            "class": type(exc).__name__ if type(exc).__name__ in _ERRORS else "FormatError",
            "field": getattr(exc, "field", None),
        }
    except Exception as exc:  # noqa: BLE001 - any reader failure is a malformed file
        answer = {"error": f"is not a readable {request['format']} file ({type(exc).__name__})", "class": "FormatError"}
    data = json.dumps(answer).encode("utf-8")
    while data:
        data = data[os.write(real_stdout, data):]
    os.close(real_stdout)
    return 0


if __name__ == "__main__":  # pragma: no cover
    # os._exit: no interpreter teardown (OCCT's static destructors are slow and may crash)
    sys.stdout.flush()
    os._exit(_child_main())
