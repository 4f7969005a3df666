# SPDX-License-Identifier: MIT
"""The peer libraries (pynumdiff, derivative, filterpy, pykalman, OneEuroFilter) in their own interpreter: the lab's side.

The peers run in :mod:`sidiff_lab.peer_worker`, a standalone script started
with the interpreter of their own virtual environment (``.venv-peers``, made
by ``make compare`` without Debian's packages), so that they get the NumPy
and SciPy they ask for while the lab keeps Debian's. The protocol is in the
worker's docstring: length-prefixed JSON headers and raw little-endian
float64 arrays on the worker's stdin and stdout.

The interpreter (:func:`find_peer_python`): the ``python`` argument, else
the environment variable ``SIDIFF_PEER_PYTHON``, else
``<repo>/.venv-peers/bin/python`` if it exists; none: no peers, and a note
saying how to install them (``make compare``).

One worker subprocess per lab process and interpreter (:func:`client`),
started at the first request and reused; the lab's job processes (spawned)
each have their own. A worker that died is started again at the next
request; so is one whose call was interrupted (the tuner's SIGALRM time
limit raises in the main thread while it waits on the pipe: the state of
the pipe is then unknown, so the worker is killed, reaped, and replaced at
the next call). An exception inside a peer method is raised here as
:class:`PeerError` and the worker keeps serving. At exit (``atexit``) every
worker is asked to quit, then killed if it does not, and reaped.

:func:`peer_methods` builds the :class:`sidiff.tuning.method.Method` objects.
Their runner (:class:`PeerRunner`) sends ``run`` requests and keeps the
worker-side seconds of its last call in ``last_seconds`` (the peer's own
call, without the IPC); what ``ns/sample`` measures is the runner's call,
IPC included (:data:`TIMED`).
"""

from __future__ import annotations

import atexit
import math
import os
import select
import subprocess
import threading
import time
from pathlib import Path
from typing import IO, Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from sidiff.tuning import clock
from sidiff.tuning.method import Method, Param

from .peer_worker import PROTOCOL, ProtocolError, read_message, write_message

__all__ = ["PEER_PACKAGES", "ENV_VAR", "DEFAULT_VENV", "WORKER", "TIMED", "PeerError", "PeerCrashed", "PeerClient", "PeerRunner",
           "find_peer_python", "client", "shutdown", "peer_methods"]

#: Peer packages, installed by ``make compare`` into .venv-peers and run in their own process.
PEER_PACKAGES = ("pynumdiff", "derivative", "filterpy", "pykalman", "OneEuroFilter")

FloatArray = NDArray[np.float64]

#: Environment variable naming the peers' interpreter.
ENV_VAR = "SIDIFF_PEER_PYTHON"
#: The peers' virtual environment that ``make compare`` creates.
DEFAULT_VENV = Path(__file__).resolve().parents[2] / ".venv-peers"
#: The worker script.
WORKER = Path(__file__).with_name("peer_worker.py")
#: What ``ns/sample`` measures for a peer method.
TIMED = "Python call inside the peer process (without the pipe)"
#: How long the first reply (imports of the peer packages) may take [s].
HELLO_TIMEOUT = 120.0
#: How long a quitting worker may take before it is killed [s].
QUIT_TIMEOUT = 5.0

_INSTALL = "`make compare` installs it into .venv-peers"


class PeerError(RuntimeError):
    """An exception inside a request, reported by the worker (which keeps serving).

    Parameters
    ----------
    kind : str
        The exception's type name in the worker.
    message : str
        Its message (one line).
    """

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"{kind}: {message}")
        self.kind = kind
        self.message = message


class PeerCrashed(RuntimeError):
    """The worker died, broke the protocol or gave no reply in time; the next call starts a new one."""


def find_peer_python(python: Optional[str] = None) -> Tuple[Optional[str], str]:
    """The peers' interpreter, and where it was found.

    Parameters
    ----------
    python : str, optional
        Path of the interpreter (wins over the rest).

    Returns
    -------
    path : str or None
        Absolute path (symbolic links kept: a venv's ``python`` is one), or
        None when there is none.
    origin : str
        ``argument``, ``$SIDIFF_PEER_PYTHON`` or ``.venv-peers`` ('' if none).
    """
    if python:
        return os.path.abspath(python), "argument"
    env = os.environ.get(ENV_VAR, "")
    if env:
        return os.path.abspath(env), f"${ENV_VAR}"
    venv = DEFAULT_VENV / "bin" / "python"
    if venv.exists():
        return str(venv), ".venv-peers"
    return None, ""


class PeerClient:
    """One worker subprocess for one interpreter, started at the first request.

    Parameters
    ----------
    python : str
        The interpreter that runs the worker.
    script : pathlib.Path, optional
        The worker script.
    """

    def __init__(self, python: str, script: Path = WORKER) -> None:
        self.python = python
        self.script = Path(script)
        self.starts = 0                  # workers started so far
        self._proc: Optional[subprocess.Popen[bytes]] = None
        self._owner = 0                  # pid of the process that started it (forked children start their own)
        self._lock = threading.RLock()
        self._hello: Optional[Dict[str, Any]] = None
        self._described: Dict[Tuple[str, float], Tuple[Tuple[Param, ...], Dict[str, float]]] = {}

    @property
    def pid(self) -> Optional[int]:
        """Process id of the current worker (None: none running)."""
        proc = self._proc
        return proc.pid if proc is not None and self._owner == os.getpid() else None

    def alive(self) -> bool:
        """Whether this process has a running worker.

        Returns
        -------
        bool
            True if the worker is started and has not exited.
        """
        proc = self._proc
        return proc is not None and self._owner == os.getpid() and proc.poll() is None

    # -- process management ---------------------------------------------

    def _start(self) -> subprocess.Popen[bytes]:
        self._discard()
        try:
            # One BLAS / OpenMP thread: the lab already runs one job per core, and threads fighting
            # over the cores make the peers' timings (and so the skip decisions) depend on the load.
            env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
            proc = subprocess.Popen([self.python, "-I", str(self.script)], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, close_fds=True, env=env)
        except OSError as exc:
            raise PeerCrashed(f"cannot start the peer worker with {self.python}: {type(exc).__name__}: {exc}") from exc
        self._proc, self._owner = proc, os.getpid()
        self.starts += 1
        return proc

    def _discard(self) -> Optional[int]:
        """Kill and reap the worker (if this process started it); returns its exit status."""
        proc, self._proc = self._proc, None
        if proc is None:
            return None
        status: Optional[int] = None
        if self._owner == os.getpid():
            try:
                if proc.poll() is None:
                    proc.kill()
                status = proc.wait(timeout=QUIT_TIMEOUT)
            except (OSError, subprocess.TimeoutExpired):
                pass
        for f in (proc.stdin, proc.stdout):
            try:
                if f is not None:
                    f.close()
            except (OSError, ValueError):
                pass
        return status

    def close(self) -> None:
        """Ask the worker to quit, kill it if it does not, and reap it."""
        with self._lock:
            proc = self._proc
            if proc is None:
                return
            if self._owner == os.getpid() and proc.poll() is None and proc.stdin is not None:
                try:
                    write_message(proc.stdin, {"op": "quit"})
                    proc.stdin.close()
                    proc.wait(timeout=QUIT_TIMEOUT)
                except (OSError, ValueError, subprocess.TimeoutExpired):
                    pass
            self._discard()

    # -- requests ---------------------------------------------------------

    def call(self, header: Dict[str, Any], arrays: Sequence[FloatArray] = (),
             timeout: Optional[float] = None) -> Tuple[Dict[str, Any], List[FloatArray]]:
        """One request and its reply (the worker is started if needed).

        Parameters
        ----------
        header : dict of str to object
            The request (``op`` and its fields).
        arrays : sequence of numpy.ndarray, optional
            Its arrays.
        timeout : float, optional
            Longest wait for the reply [s] (default: no limit).

        Returns
        -------
        header : dict of str to object
            The reply.
        arrays : list of numpy.ndarray of float64
            Its arrays.

        Raises
        ------
        PeerError
            The request raised an exception in the worker (which keeps serving).
        PeerCrashed
            The worker died, broke the protocol or did not reply in time.

        Notes
        -----
        Any other exception while the request is under way (the tuner's
        SIGALRM time limit, KeyboardInterrupt) kills and reaps the worker
        before it propagates: the next call starts a new one.
        """
        with self._lock:
            proc = self._proc
            if proc is None or self._owner != os.getpid() or proc.poll() is not None:
                proc = self._start()
            try:
                try:
                    write_message(_pipe(proc.stdin), header, arrays)
                except BrokenPipeError:          # it died after its last reply: it never saw this request
                    proc = self._start()
                    write_message(_pipe(proc.stdin), header, arrays)
                reader = _pipe(proc.stdout)
                if timeout is not None:
                    ready, _, _ = select.select([reader], [], [], timeout)
                    if not ready:
                        raise PeerCrashed(f"the peer worker ({self.python}) gave no reply within {timeout:g} s")
                reply, out = read_message(reader)
            except (EOFError, ProtocolError, OSError) as exc:
                status = self._discard()
                raise PeerCrashed(f"the peer worker ({self.python}) stopped during {header.get('op')!r} "
                                  f"(exit status {status}): {exc}") from exc
            except BaseException:
                self._discard()
                raise
        if not reply.get("ok"):
            err = reply.get("error") or {}
            raise PeerError(str(err.get("type", "Error")), str(err.get("message", "")))
        return reply, out

    def hello(self, h: float = 0.2) -> Dict[str, Any]:
        """The worker's ``hello`` (cached per client: the packages do not change).

        Parameters
        ----------
        h : float, optional
            Sampling period for the spaces and defaults listed [s].

        Returns
        -------
        dict of str to object
            See :mod:`sidiff_lab.peer_worker` (protocol, versions, failed, notes, methods).
        """
        with self._lock:
            if self._hello is None:
                reply, _ = self.call({"op": "hello", "h": float(h)}, timeout=HELLO_TIMEOUT)
                self._hello = reply
                for m in reply.get("methods", []):
                    self._described[(m["name"], float(h))] = _parse_space(m)
            return self._hello

    def describe(self, name: str, h: float) -> Tuple[Tuple[Param, ...], Dict[str, float]]:
        """Parameter space and defaults of ``name`` for sampling period ``h`` (cached).

        Parameters
        ----------
        name : str
            Name of the peer method.
        h : float
            Sampling period [s].

        Returns
        -------
        space : tuple of Param
            The tuned parameters.
        defaults : dict of str to float
            The default parameters.
        """
        key = (name, float(h))
        with self._lock:
            if key not in self._described:
                reply, _ = self.call({"op": "describe", "name": name, "h": float(h)})
                self._described[key] = _parse_space(reply)
            space, defaults = self._described[key]
        return space, dict(defaults)

    def run(self, name: str, h: float, params: Mapping[str, float],
            y: FloatArray) -> Tuple[FloatArray, FloatArray, float]:
        """Velocity and acceleration of ``y`` by the peer method ``name``.

        Parameters
        ----------
        name, h : str, float
            As for :meth:`describe`.
        params : mapping of str to float
            Parameters (the missing ones take their default).
        y : numpy.ndarray
            The samples.

        Returns
        -------
        velocity, acceleration : numpy.ndarray of float64
            Aligned on t_{k+1}, one per sample.
        seconds : float
            Wall time of the method's call inside the worker [s].
        """
        y = np.ascontiguousarray(y, dtype=np.float64).reshape(-1)
        t0 = time.perf_counter()
        try:
            reply, out = self.call({"op": "run", "name": name, "h": float(h),
                                    "params": {k: float(v) for k, v in params.items()}}, [y])
        except BaseException:
            clock.add_child(time.perf_counter() - t0)     # no reply: its CPU time is unknown, count the wait
            raise
        clock.add_child(float(reply.get("cpu_seconds", time.perf_counter() - t0)))
        if len(out) != 2 or out[0].shape != y.shape or out[1].shape != y.shape:
            raise PeerCrashed(f"{name}: reply with {len(out)} arrays of shapes {[a.shape for a in out]}")
        return out[0], out[1], float(reply.get("seconds", math.nan))

    def sleep(self, seconds: float) -> None:
        """Make the worker sleep (for testing interrupted calls).

        Parameters
        ----------
        seconds : float
            How long [s].
        """
        self.call({"op": "sleep", "seconds": float(seconds)})


def _pipe(stream: Optional[IO[bytes]]) -> IO[bytes]:
    if stream is None:
        raise PeerCrashed("the peer worker has no pipe")
    return stream


def _parse_space(d: Mapping[str, Any]) -> Tuple[Tuple[Param, ...], Dict[str, float]]:
    space = tuple(Param(str(p["name"]), float(p["low"]), float(p["high"]), log=bool(p.get("log", False)),
                        integer=bool(p.get("integer", False))) for p in d.get("space", []))
    return space, {str(k): float(v) for k, v in (d.get("defaults") or {}).items()}


_CLIENTS: Dict[str, PeerClient] = {}
_CLIENTS_LOCK = threading.Lock()


def client(python: str) -> PeerClient:
    """This process's client for the interpreter ``python`` (one per interpreter).

    Parameters
    ----------
    python : str
        The interpreter.

    Returns
    -------
    PeerClient
        The client (its worker starts at the first request).
    """
    key = os.path.abspath(python)
    with _CLIENTS_LOCK:
        c = _CLIENTS.get(key)
        if c is None:
            c = _CLIENTS[key] = PeerClient(key)
        return c


def shutdown() -> None:
    """Stop every worker this process started (registered with ``atexit``)."""
    with _CLIENTS_LOCK:
        clients = list(_CLIENTS.values())
    for c in clients:
        c.close()


atexit.register(shutdown)


class PeerRunner:
    """The runner ``y -> (velocity, acceleration)`` of one peer method, h and parameters fixed.

    Parameters
    ----------
    peer : PeerClient
        The client that runs it.
    name : str
        Name of the peer method.
    h : float
        Sampling period [s].
    params : mapping of str to float
        Parameters.

    Attributes
    ----------
    last_seconds : float
        Wall time of the last call inside the worker [s] (NaN before the first).
    """

    def __init__(self, peer: PeerClient, name: str, h: float, params: Mapping[str, float]) -> None:
        self.peer = peer
        self.name = name
        self.h = float(h)
        self.params = {k: float(v) for k, v in params.items()}
        self.last_seconds = math.nan

    def __call__(self, y: FloatArray) -> Tuple[FloatArray, FloatArray]:
        """Run the method on ``y``.

        Parameters
        ----------
        y : numpy.ndarray
            The samples.

        Returns
        -------
        tuple of numpy.ndarray of float64
            Velocity and acceleration aligned on t_{k+1}.
        """
        self.last_seconds = math.nan
        v, a, seconds = self.peer.run(self.name, self.h, self.params, y)
        self.last_seconds = seconds
        return v, a


def _method(peer: PeerClient, info: Mapping[str, Any]) -> Method:
    name = str(info["name"])

    def space(h: float) -> Tuple[Param, ...]:
        return peer.describe(name, h)[0]

    def default(h: float) -> Dict[str, float]:
        return peer.describe(name, h)[1]

    def factory(h: float, params: Dict[str, float]) -> PeerRunner:
        return PeerRunner(peer, name, h, params)

    return Method(name, str(info["family"]), bool(info["causal"]), str(info["library"]), space, default, factory,
                  str(info.get("note", "")), TIMED)


def _absent(why: str) -> List[str]:
    """One note per peer package when none can run."""
    return [f"{pkg}: not installed ({why}); its methods were not run ({_INSTALL})" for pkg in PEER_PACKAGES]


def peer_methods(python: Optional[str] = None,
                 include_selftest: bool = False) -> Tuple[List[Method], List[str], Dict[str, str]]:
    """The peer methods, served by a worker run with the peers' interpreter.

    Parameters
    ----------
    python : str, optional
        The interpreter (default: :func:`find_peer_python`'s discovery).
    include_selftest : bool, optional
        Include the worker's own ``selftest-central`` (for tests).

    Returns
    -------
    methods : list of Method
        The available peer methods (none when there is no interpreter or
        the worker did not start).
    notes : list of str
        One line per package or method left out.
    versions : dict of str to str
        Versions of the peer packages and of the peers' Python, NumPy, SciPy.
    """
    path, origin = find_peer_python(python)
    if path is None:
        return [], _absent(f"no peer interpreter: no --peer-python, no ${ENV_VAR}, no {DEFAULT_VENV}/bin/python"), {}
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        return [], _absent(f"the peer interpreter {path} ({origin}) is not an executable file"), {}
    peer = client(path)
    try:
        hello = peer.hello()
    except (PeerCrashed, PeerError) as exc:
        return [], _absent(f"the peer worker did not start with {path}: {exc}"), {}
    if hello.get("protocol") != PROTOCOL:
        peer.close()
        return [], _absent(f"the peer worker at {path} speaks protocol {hello.get('protocol')}, not {PROTOCOL}"), {}
    notes = [f"{pkg}: not installed in the peer interpreter {path} ({why}); its methods were not run "
             f"({_INSTALL})" for pkg, why in dict(hello.get("failed") or {}).items()]
    notes += [str(n) for n in hello.get("notes") or []]
    versions = {str(k): str(v) for k, v in dict(hello.get("versions") or {}).items()}
    if versions:
        deps = dict(hello.get("dependencies") or {})
        extra = "".join(f", {k} {v}" for k, v in deps.items() if k == "scipy")
        versions["peer python"] = f"{hello.get('python')} (numpy {hello.get('numpy')}{extra})"
    methods = [_method(peer, m) for m in hello.get("methods", [])
               if include_selftest or m.get("family") != "selftest"]
    if not methods:
        peer.close()
    return methods, notes, versions
