"""Every numba kernel of dfpipe: one decorator module, one on-disk cache, serial/parallel builds.

Kernels are compiled at most once per installed source, numba version and machine type, then
loaded from disk by every later process (a Snakemake job is a fresh process each time).

Cache folder
    ``$NUMBA_CACHE_DIR`` if set (numba's own variable; the workflow's ``numba_cache_dir`` key
    exports it), else ``$XDG_CACHE_HOME/dfpipe/numba`` (``~/.cache/dfpipe/numba``). Inside it:
    ``<software key>_<machine key>/<subpackage>-<source hash>/``. The software key holds the
    dfpipe, numba, llvmlite, NumPy and Python versions; the machine key the CPU name numba
    compiles for (``NUMBA_CPU_NAME`` if set, else the host's) and a hash of its feature flags;
    the source hash covers every ``.py`` file of the kernel's subpackage (runout, reservoir,
    rheology) and this module (a kernel outside dfpipe: its own file). numba's own staleness
    check hashes only the kernel's own file, so a kernel that inlines a helper from another file
    of its subpackage would otherwise load stale code after that file changed; an edit outside
    the subpackage keeps its kernels. A kernel may therefore call kernels of its own subpackage
    only.
    An editable install and a reinstalled wheel are alike: same source bytes, same folder.
    Old folders are not pruned; delete the cache folder to reclaim the space.

Concurrency
    numba writes each cache file atomically (temporary file + rename), but a function's index
    is read, extended and rewritten without a lock: two processes saving two signatures or
    builds of one function at once can leave an index naming a data file that holds the other
    one's code (the race behind numba's GitHub reports #4807 and #10128; its developers proposed a file
    lock). Here every compilation holds an exclusive ``fcntl.flock`` on ``<function>.lock`` in
    the cache folder: the first process compiles and saves, the others wait, then load what it
    saved. Locks are taken in call-graph order (a kernel's lock, then its callees'), so acyclic
    call graphs cannot deadlock. Where the file system refuses locks (some Lustre mounts) a
    warning is logged once and compilation goes on unlocked; warm the cache first then
    (``dfpipe compile``).

Serial and parallel builds
    Each particle loop (``particle_loop``) is compiled twice, serial and ``parallel=True``, both
    cached (in one index, keyed apart). Launching a parallel region costs far more than a small
    loop on a loaded 2-core machine, so a solver runs the serial build below a particle count
    (``use_parallel(n, minimum)``: runout ``RUNOUT_PARALLEL_MIN``, reservoir
    ``Settings.serial_below``); a build is only compiled when a run first needs it.

    OpenMP worker threads sleep between parallel regions (OMP_WAIT_POLICY=PASSIVE unless the
    user set it or GOMP_SPINCOUNT): libgomp's default spin lets an idle worker hold a core while
    the working thread shares the other with whatever else runs (worst when that is another
    spinning parallel program). Sleeping makes each region wait for a wake-up, which small runs
    feel, hence the serial build below the threshold. Measured on the runout, 2 threads, shared
    2-core machine, particle-steps/s (1 thread: 2.1e6 and 1.5e6):

      wait policy          dam break 78k: quiet / other work running   Furue ~7k, forced parallel
      libgomp default      3.7-3.9e6 / 0.6-1.5e6                        2.4-2.5e6
      PASSIVE              2.8-3.5e6 / 2.0-2.8e6                        1.3e6
      GOMP_SPINCOUNT=1e4   3.6-3.8e6 / 0.6-1.9e6                        2.0-2.4e6

    The policy is read when libgomp loads (the first parallel region), so it is set at import.

Log
    The first kernel that is not in the cache logs ``compiling numba kernels ...``; solvers log
    ``kernel_report()`` after their first time step (compiled or loaded, and how long).
"""

from __future__ import annotations

import os

if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = "PASSIVE"

import contextlib  # noqa: E402
import hashlib  # noqa: E402
import logging  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numba as nb  # noqa: E402
from numba.core import caching, sigutils  # noqa: E402
from numba.core.compiler_lock import global_compiler_lock  # noqa: E402
from numba.core.registry import CPUDispatcher  # noqa: E402

try:
    import fcntl
except ImportError:  # not POSIX: no cross-process lock (warm the cache with `dfpipe compile`)
    fcntl = None

log = logging.getLogger("dfpipe.numba")

RUNOUT_PARALLEL_MIN = 20000  # particles; the runout runs the serial build below (see the table above)

_PACKAGE = Path(__file__).resolve().parent
_state = {"parallel": False, "force": None}
_registry: list["Kernel"] = []
_root_override: list[str] = []


# -- cache folder and key -----------------------------------------------------------------
def cache_root() -> Path:
    """The folder the user chose (``NUMBA_CACHE_DIR``), else the per-user default."""
    if _root_override:
        return Path(_root_override[-1]).expanduser()
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:  # $USER, $TMPDIR, ~: expanded here, not by a shell (the workflow exports it quoted)
        return Path(os.path.expandvars(env)).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "dfpipe" / "numba"


def set_cache_root(path: str | os.PathLike | None) -> None:
    """Use ``path`` instead of ``NUMBA_CACHE_DIR`` for kernels not yet loaded (``dfpipe compile --cache-dir``)."""
    _root_override.clear()
    if path:
        _root_override.append(os.fspath(path))


def software_key() -> str:
    import llvmlite
    import numpy

    from dfpipe import __version__

    np_ver = ".".join(numpy.__version__.split(".")[:2])
    return (f"dfpipe-{__version__}_numba-{nb.__version__}_llvmlite-{llvmlite.__version__}_numpy-{np_ver}"
            f"_py{sys.version_info[0]}{sys.version_info[1]}")


_machine: list[str] = []


def machine_key() -> str:
    """CPU name numba compiles for, and a hash of its feature flags (what its machine code assumes)."""
    if not _machine:
        import llvmlite.binding as ll

        name = os.environ.get("NUMBA_CPU_NAME") or ll.get_host_cpu_name()
        features = os.environ.get("NUMBA_CPU_FEATURES") or ll.get_host_cpu_features().flatten()
        _machine.append(f"{name}-{hashlib.sha256(features.encode()).hexdigest()[:8]}")
    return _machine[0]


def cache_key() -> str:
    """The folder under the cache root for this installation and machine type."""
    return f"{software_key()}_{machine_key()}"


_source_hashes: dict[str, str] = {}


def _source_group(py_file: str) -> tuple[str, list[Path]]:
    """The name and files whose source a kernel of ``py_file`` may depend on: its dfpipe
    subpackage's .py files; a file outside dfpipe (a test, a benchmark) only itself."""
    path = Path(py_file).resolve()
    try:
        rel = path.relative_to(_PACKAGE)
    except ValueError:
        return path.stem, [path]
    if len(rel.parts) == 1:
        return "dfpipe", [path]
    return rel.parts[0], sorted((_PACKAGE / rel.parts[0]).glob("*.py"))


def source_hash(py_file: str) -> tuple[str, str]:
    """(group name, hash of the group's .py files and of this module) for a kernel defined in ``py_file``."""
    name, files = _source_group(py_file)
    key = "|".join(map(str, files))
    if key not in _source_hashes:
        h = hashlib.sha256()
        for f in [Path(__file__).resolve(), *files]:
            h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
        _source_hashes[key] = h.hexdigest()[:16]
    return name, _source_hashes[key]


def kernel_folder(py_file: str) -> Path:
    """The cache folder of the kernels defined in ``py_file``."""
    name, digest = source_hash(py_file)
    return cache_root() / cache_key() / f"{name}-{digest}"


class _Locator(caching._CacheLocator):
    """numba cache locator: the dfpipe folder of the function's subpackage."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._path = str(kernel_folder(py_file))

    def get_cache_path(self):
        return self._path

    def get_source_stamp(self):
        return source_hash(self._py_file)[1]

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError as exc:
            _warn_once("unwritable", "numba cache folder %s is not writable (%s): kernels are compiled in every "
                       "process; set NUMBA_CACHE_DIR", self._path, exc)
            return None
        return self


class _Impl(caching.CompileResultCacheImpl):
    _locator_classes = [_Locator]


class _KernelCache(caching.FunctionCache):
    """numba's function cache in the dfpipe folder, the build (serial/parallel) in the index key,
    saves under the function's lock."""

    _impl_class = _Impl

    def __init__(self, py_func, variant: str):
        self._variant = variant
        super().__init__(py_func)

    @property
    def lock_path(self) -> str:
        return os.path.join(self._cache_path, self._impl.filename_base + ".lock")

    def _index_key(self, sig, codegen):
        return super()._index_key(sig, codegen) + (self._variant,)

    def load_overload(self, sig, target_context):
        cres = super().load_overload(sig, target_context)
        if cres is None:
            _announce(self._cache_path)
        return cres

    def save_overload(self, sig, data):
        with _file_lock(self.lock_path):
            super().save_overload(sig, data)


# -- cross-process lock --------------------------------------------------------------------
_thread_lock = threading.RLock()
_held: dict[str, list] = {}  # lock path -> [file object or None, depth]
_warned: set[str] = set()


def _warn_once(tag: str, msg: str, *args) -> None:
    if tag not in _warned:
        _warned.add(tag)
        log.warning(msg, *args)


@contextlib.contextmanager
def _file_lock(path: str):
    """Exclusive flock on ``path``, re-entrant within the process."""
    with _thread_lock:
        entry = _held.get(path)
        if entry is None:
            f = None
            if fcntl is not None:
                try:
                    f = open(path, "a+b")
                    fcntl.flock(f.fileno(), fcntl.LOCK_EX)
                except OSError as exc:
                    if f is not None:
                        f.close()
                    f = None
                    _warn_once("flock", "cannot lock %s (%s): compiling without a cross-process lock; warm "
                               "the cache with `dfpipe compile` before starting jobs in parallel", path, exc)
            entry = _held[path] = [f, 0]
        entry[1] += 1
        try:
            yield
        finally:
            entry[1] -= 1
            if entry[1] == 0:
                del _held[path]
                if entry[0] is not None:
                    fcntl.flock(entry[0].fileno(), fcntl.LOCK_UN)
                    entry[0].close()


# -- dispatcher -------------------------------------------------------------------------------
# wait_s: time spent waiting for the cache lock held by another process compiling the same kernels
# (a kernel that process wrote is then "loaded" here; the wait is not load time)
_stats = {"compiled": 0, "loaded": 0, "compile_s": 0.0, "load_s": 0.0, "wait_s": 0.0, "depth": 0}
_reported = {"compiled": 0, "loaded": 0, "compile_s": 0.0, "load_s": 0.0, "wait_s": 0.0}
_announced: list[str] = []


def _announce(folder: str) -> None:
    if not _announced:
        _announced.append(folder)
        log.info("compiling numba kernels (first run of this code on this machine type; cache %s)...", folder)


class Kernel(CPUDispatcher):
    """numba's CPU dispatcher with the dfpipe cache; each compilation holds the function's lock."""

    def __init__(self, py_func, variant: str = "serial", **options):
        options.setdefault("nopython", True)
        options.setdefault("boundscheck", None)
        super().__init__(py_func=py_func, locals={}, targetoptions=options)
        self._variant = variant
        self._cache_ready = False  # the cache is made on first compilation: its folder may be set after import
        _registry.append(self)

    @property
    def kernel_cache(self):
        if not self._cache_ready:
            try:
                self._cache = _KernelCache(self.py_func, self._variant)
            except RuntimeError:  # no writable folder (warned): compile without a cache
                self._cache = caching.NullCache()
            self._cache_ready = True
        return self._cache

    def enable_caching(self):
        self._cache_ready = False

    @property
    def variant(self) -> str:
        """The build: "serial" or "parallel"."""
        return self._variant

    def cached_signatures(self) -> list:
        """Signatures of this build in the on-disk cache for the current source (empty if none)."""
        cache = self.kernel_cache
        if not isinstance(cache, _KernelCache):
            return []
        index = cache._cache_file._load_index()
        return [key[0] for key in index if key[-1] == self._variant]

    @property
    def stats(self):
        self.kernel_cache
        return super().stats

    def compile(self, sig):
        args, _ = sigutils.normalize_signature(sig)
        if tuple(args) in self.overloads:
            return super().compile(sig)
        with global_compiler_lock:  # numba's process lock first, then ours: one order everywhere
            cache = self.kernel_cache
            lock = cache.lock_path if isinstance(cache, _KernelCache) else None
            outer = _stats["depth"] == 0
            if outer:
                t0, compiled0 = time.perf_counter(), _stats["compiled"]
            misses, hits = sum(self._cache_misses.values()), sum(self._cache_hits.values())
            _stats["depth"] += 1
            try:
                t_wait = time.perf_counter()
                with _file_lock(lock) if lock else contextlib.nullcontext():
                    waited = time.perf_counter() - t_wait
                    _stats["wait_s"] += waited
                    if outer:
                        t0 += waited
                    return super().compile(sig)
            finally:
                _stats["depth"] -= 1
                if sum(self._cache_misses.values()) > misses:
                    _stats["compiled"] += 1
                elif sum(self._cache_hits.values()) > hits:
                    _stats["loaded"] += 1
                if outer:
                    key = "compile_s" if _stats["compiled"] > compiled0 else "load_s"
                    _stats[key] += time.perf_counter() - t0


def jit(fn=None, **options):
    """``numba.njit`` with the dfpipe cache (``cache=True`` is implied)."""
    options.pop("cache", None)

    def wrap(f):
        return Kernel(f, "parallel" if options.get("parallel") else "serial", **options)

    return wrap(fn) if fn is not None else wrap


class Dual:
    """A particle loop's serial and parallel builds; calls go to the one ``use_parallel`` chose."""

    def __init__(self, fn, **opts):
        self.ser = Kernel(fn, "serial", **opts)
        self.par = Kernel(fn, "parallel", parallel=True, **opts)
        self.py_func = fn
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__
        self.__wrapped__ = fn

    def __call__(self, *args):
        return (self.par if _state["parallel"] else self.ser)(*args)


def particle_loop(fastmath: bool = True):
    """Decorator for a loop over particles written with ``numba.prange`` (called from Python only)."""
    return lambda fn: Dual(fn, fastmath=fastmath)


def use_parallel(n_particles: int, minimum: int) -> bool:
    """Pick the build for the next particle loops: parallel from ``minimum`` particles on, if threads > 1."""
    force = _state["force"]
    if force is not None:
        _state["parallel"] = force == "parallel"
    else:
        _state["parallel"] = n_particles >= minimum and nb.get_num_threads() > 1
    return _state["parallel"]


def parallel_chosen() -> bool:
    """Whether the particle loops now run their parallel build: the forced build if one is forced
    (``forced``), else the last ``use_parallel`` choice."""
    force = _state["force"]
    return force == "parallel" if force is not None else _state["parallel"]


@contextlib.contextmanager
def forced(build: str | None):
    """Run every particle loop in one build ("serial" or "parallel"), whatever the size (``dfpipe compile``)."""
    before = _state["force"], _state["parallel"]
    _state["force"] = build
    try:
        yield
    finally:
        _state["force"], _state["parallel"] = before


# -- report ---------------------------------------------------------------------------------
def kernels() -> list[Kernel]:
    """Every kernel dispatcher defined so far (serial and parallel builds separately)."""
    return list(_registry)


def statistics() -> dict:
    """Kernels compiled / loaded from the cache in this process, and the seconds each took."""
    return {k: _stats[k] for k in ("compiled", "loaded", "compile_s", "load_s", "wait_s")}


def process_seconds() -> float | None:
    """Seconds since this process started (Linux), else None."""
    try:
        with open("/proc/self/stat", "rb") as f:
            start_ticks = int(f.read().rsplit(b")", 1)[1].split()[19])
        with open("/proc/uptime", "rb") as f:
            uptime = float(f.read().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def unreported() -> bool:
    """True if kernels were compiled or loaded since the last ``kernel_report``."""
    s = statistics()
    return s["compiled"] != _reported["compiled"] or s["loaded"] != _reported["loaded"]


def kernel_report(what: str = "first time step") -> str:
    """One log line: kernels compiled or loaded since the last report, and the process age."""
    s = statistics()
    d = {k: s[k] - _reported[k] for k in _reported}
    _reported.update(s)
    if d["compiled"]:
        msg = (f"compiled {d['compiled']} numba kernels in {d['compile_s']:.1f} s (first run of this code on this "
               f"machine type; now cached in {cache_root()})")
        if d["loaded"]:
            msg += f", {d['loaded']} loaded from the cache in {d['load_s']:.2f} s"
    elif d["loaded"]:
        msg = f"{d['loaded']} numba kernels loaded from the cache in {d['load_s']:.2f} s"
    else:
        msg = "no numba kernel compiled or loaded"
    if d["wait_s"] >= 0.5:
        msg += (f"; waited {d['wait_s']:.1f} s for another process compiling the same kernels into the cache "
                "(what it wrote counts as loaded here)")
    age = process_seconds()
    if what:
        msg = f"{what} done" + (f" {age:.2f} s after process start" if age is not None else "") + f"; {msg}"
    return msg
