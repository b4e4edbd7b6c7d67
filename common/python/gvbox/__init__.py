"""gvbox: a vibrated bed of grains in continuum theory and molecular dynamics, from Python.

A thin layer (ctypes) over gvbox's shared libraries (libgvbox_haff, libgvbox_md; their C
interface is documented in gvbox_haff.h and gvbox_md.h). It implements J. Lee, "Scaling
behavior of granular particles in a vibrating box", arXiv cond-mat/9502028, and the kinetic
theory beyond it. Units are CGS; T is the granular temperature per unit mass (cm^2/s^2);
heights are measured from the plate's mean position.

    import gvbox
    p = gvbox.solve(closure="kinetic", x=3.0)        # the steady bed at x = A f = 3 cm/s
    p.y, p.T, p.phi                                  # numpy arrays
    p.T_wall, p.y_exp, p.error_estimate              # scalars
    run = gvbox.read_md("data/md/runs/default/md_default")
    t = gvbox.compare("data/md/runs/default/md_default", closures=("kinetic", "qi"))
    t["T_cell0"], t["md_T_cell0"], t["md_T_cell0_sem"]
    r = gvbox.md_run(N=50, runs=2, outdir="out")     # runs md (seconds to minutes)

A scene is given as a file (scene="bed.scene"), as text (scene_text="N = 80\\nf = 20"), as a
dict of keys, or as keyword arguments (N=80, f=20); later ones override earlier ones. The keys
are those of `haff keys` and `md run --help` (gvbox.scene_defaults() lists them). A failure
raises gvbox.Error (gvbox.InputError, also a ValueError, for bad input) with the library's
message.

The libraries are found in, in order: the directory in the environment variable GVBOX_LIBDIR,
the one recorded when this module was built or installed, and the system's library path.
"""

import ctypes
import ctypes.util
import os
import tempfile

import numpy as np

__all__ = ["solve", "sweep", "compare", "md_run", "read_md", "scene_defaults", "version",
           "Profile", "Table", "Error", "InputError"]

_STATUS = {0: "ok", -1: "invalid input", -2: "out of memory", -3: "i/o error",
           -4: "no convergence", -5: "library failure", -6: "internal error",
           -7: "unstable", -8: "stopped"}


class Error(Exception):
    """A gvbox function failed: .code is the library's status, str() its message."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code
        self.status = _STATUS.get(code, str(code))


class InputError(Error, ValueError):
    """Bad input (GVBOX_EINVAL): a scene key out of range, a malformed or foreign file."""


class _Err(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("message", ctypes.c_char * 1024)]


def _raise(err):
    msg = err.message.decode("utf-8", "replace")
    raise (InputError if err.code == -1 else Error)(err.code, msg)


def _libdirs():
    dirs = []
    if os.environ.get("GVBOX_LIBDIR"):
        dirs.append(os.environ["GVBOX_LIBDIR"])
    try:
        from . import _config
        d = _config.LIBDIR
        if not os.path.isabs(d):
            d = os.path.normpath(os.path.join(os.path.dirname(__file__), d))
        dirs.append(d)
    except ImportError:
        pass
    return dirs


def _load(name):
    soname = "lib%s.so.0" % name
    tried = []
    for d in _libdirs():
        path = os.path.join(d, soname)
        if os.path.exists(path):
            return ctypes.CDLL(path)
        tried.append(path)
    found = ctypes.util.find_library(name)
    try:
        return ctypes.CDLL(found or soname)
    except OSError as e:
        raise ImportError("gvbox: cannot load %s (tried %s and the system's path; set "
                          "GVBOX_LIBDIR to the directory that holds it): %s"
                          % (soname, ", ".join(tried) or "no recorded directory", e))


_common = _load("gvbox_common")
_haff = _load("gvbox_haff")
_md = _load("gvbox_md")

_P = ctypes.c_void_p
_S = ctypes.c_char_p
_Z = ctypes.c_size_t
_E = ctypes.POINTER(_Err)


def _sig(lib, name, res, *args):
    f = getattr(lib, name)
    f.restype = res
    f.argtypes = list(args)
    return f


_c = {}
for _n, _r, _a in [
        ("gvbox_version", _S, ()),
        ("gvbox_build", _S, ()),
        ("gvbox_scene_alloc", ctypes.c_int, (ctypes.POINTER(_P), _E)),
        ("gvbox_scene_free", None, (_P,)),
        ("gvbox_scene_load_file", ctypes.c_int, (_P, _S, _E)),
        ("gvbox_scene_load_text", ctypes.c_int, (_P, _S, _S, _E)),
        ("gvbox_scene_set", ctypes.c_int, (_P, _S, _S, _E)),
        ("gvbox_scene_get", _S, (_P, _S)),
        ("gvbox_scene_nkeys", _Z, (_P,)),
        ("gvbox_scene_key_name", _S, (_P, _Z)),
        ("gvbox_profile_size", _Z, (_P,)),
        ("gvbox_profile_column", ctypes.POINTER(ctypes.c_double), (_P, _S)),
        ("gvbox_profile_ncolumns", _Z, (_P,)),
        ("gvbox_profile_column_name", _S, (_P, _Z)),
        ("gvbox_profile_scalar", ctypes.c_double, (_P, _S)),
        ("gvbox_profile_nscalars", _Z, (_P,)),
        ("gvbox_profile_scalar_name", _S, (_P, _Z)),
        ("gvbox_profile_text", _S, (_P, _S)),
        ("gvbox_profile_ntexts", _Z, (_P,)),
        ("gvbox_profile_text_name", _S, (_P, _Z)),
        ("gvbox_profile_nwarnings", _Z, (_P,)),
        ("gvbox_profile_warning", _S, (_P, _Z)),
        ("gvbox_profile_free", None, (_P,)),
        ("gvbox_table_rows", _Z, (_P,)),
        ("gvbox_table_columns", _Z, (_P,)),
        ("gvbox_table_column_name", _S, (_P, _Z)),
        ("gvbox_table_is_text", ctypes.c_int, (_P, _Z)),
        ("gvbox_table_number", ctypes.c_double, (_P, _Z, _Z)),
        ("gvbox_table_text", _S, (_P, _Z, _Z)),
        ("gvbox_table_free", None, (_P,))]:
    _c[_n] = _sig(_common, _n, _r, *_a)
_c["gvbox_haff_solve"] = _sig(_haff, "gvbox_haff_solve", ctypes.c_int, _P, ctypes.c_uint,
                              ctypes.POINTER(_P), _E)
_c["gvbox_haff_sweep"] = _sig(_haff, "gvbox_haff_sweep", ctypes.c_int, _P,
                              ctypes.POINTER(ctypes.c_double), _Z, ctypes.POINTER(_P), _E)
_c["gvbox_haff_compare"] = _sig(_haff, "gvbox_haff_compare", ctypes.c_int, _S, _S, _S, _S,
                                ctypes.POINTER(_P), _E)
_c["gvbox_md_run"] = _sig(_md, "gvbox_md_run", ctypes.c_int, _P, _S, ctypes.c_int, _E)
_c["gvbox_md_read"] = _sig(_md, "gvbox_md_read", ctypes.c_int, _S, _S, _S,
                           ctypes.POINTER(_P), _E)


def _b(s):
    return None if s is None else os.fsencode(s)


def _u(b):
    return None if b is None else b.decode("utf-8", "replace")


def _call(name, *args):
    err = _Err()
    rc = _c[name](*args, ctypes.byref(err))
    if rc != 0:
        _raise(err)


def version():
    """The library's version (and its build's git hash)."""
    return "%s (%s)" % (_u(_c["gvbox_version"]()), _u(_c["gvbox_build"]()))


def _text(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


class _Scene:
    """A scene handle built from a file, text, a dict and keywords (freed on exit)."""

    def __init__(self, scene=None, scene_text=None, keys=None):
        self.h = _P()
        _call("gvbox_scene_alloc", ctypes.byref(self.h))
        try:
            if isinstance(scene, dict):
                self._set(scene)
            elif scene is not None:
                _call("gvbox_scene_load_file", self.h, _b(os.fspath(scene)))
            if scene_text is not None:
                _call("gvbox_scene_load_text", self.h, _b(scene_text), b"scene_text")
            self._set(keys or {})
        except Exception:
            self.close()
            raise

    def _set(self, d):
        for k, v in d.items():
            if v is not None:
                _call("gvbox_scene_set", self.h, _b(str(k)), _b(_text(v)))

    def close(self):
        if self.h:
            _c["gvbox_scene_free"](self.h)
            self.h = _P()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def scene_defaults():
    """Every scene key with its default value (text; None for an optional key unset)."""
    with _Scene() as s:
        n = _c["gvbox_scene_nkeys"](s.h)
        names = [_u(_c["gvbox_scene_key_name"](s.h, i)) for i in range(n)]
        return {k: _u(_c["gvbox_scene_get"](s.h, _b(k))) for k in names}


class Profile:
    """Named columns (numpy arrays of one length), scalars, texts and warnings.

    Attribute access finds a column, then a scalar, then a text: p.T, p.T_wall, p.closure.
    """

    def __init__(self, columns, scalars, texts, warnings):
        self.columns = columns
        self.scalars = scalars
        self.texts = texts
        self.warnings = warnings

    def __getattr__(self, name):
        for d in ("columns", "scalars", "texts"):
            m = self.__dict__.get(d, {})
            if name in m:
                return m[name]
        raise AttributeError("profile has no column, scalar or text %r" % name)

    def __getitem__(self, name):
        return self.__getattr__(name)

    def __len__(self):
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __repr__(self):
        return "<gvbox.Profile: %d points, columns %s, %d scalars>" % (
            len(self), ", ".join(self.columns), len(self.scalars))


def _profile(h):
    try:
        n = _c["gvbox_profile_size"](h)
        cols = {}
        for i in range(_c["gvbox_profile_ncolumns"](h)):
            name = _c["gvbox_profile_column_name"](h, i)
            ptr = _c["gvbox_profile_column"](h, name)
            cols[_u(name)] = np.ctypeslib.as_array(ptr, shape=(n,)).copy() if n else \
                np.empty(0)
        sc = {}
        for i in range(_c["gvbox_profile_nscalars"](h)):
            name = _c["gvbox_profile_scalar_name"](h, i)
            sc[_u(name)] = float(_c["gvbox_profile_scalar"](h, name))
        tx = {}
        for i in range(_c["gvbox_profile_ntexts"](h)):
            name = _c["gvbox_profile_text_name"](h, i)
            tx[_u(name)] = _u(_c["gvbox_profile_text"](h, name))
        warn = [_u(_c["gvbox_profile_warning"](h, i))
                for i in range(_c["gvbox_profile_nwarnings"](h))]
        return Profile(cols, sc, tx, warn)
    finally:
        _c["gvbox_profile_free"](h)


class Table:
    """Rows of named columns: t["name"] is a numpy array (numbers) or a list (text)."""

    def __init__(self, columns):
        self.columns = columns

    def __getitem__(self, name):
        return self.columns[name]

    def __len__(self):
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def rows(self):
        """The rows, each a dict of column name to value."""
        for i in range(len(self)):
            yield {k: v[i] for k, v in self.columns.items()}

    def __repr__(self):
        return "<gvbox.Table: %d rows, columns %s>" % (len(self), ", ".join(self.columns))


def _table(h):
    try:
        nr, nc = _c["gvbox_table_rows"](h), _c["gvbox_table_columns"](h)
        cols = {}
        for j in range(nc):
            name = _u(_c["gvbox_table_column_name"](h, j))
            if _c["gvbox_table_is_text"](h, j):
                cols[name] = [_u(_c["gvbox_table_text"](h, i, j)) for i in range(nr)]
            else:
                cols[name] = np.array([_c["gvbox_table_number"](h, i, j) for i in range(nr)],
                                      dtype=float)
        return Table(cols)
    finally:
        _c["gvbox_table_free"](h)


def solve(scene=None, closure=None, uncertainty=False, scene_text=None, **keys):
    """The steady bed of the scene under a closure (qi, haff, kinetic or auto: the scene's).

    Returns a Profile: columns y (cm, from the theory's wall: .wall_plane), T, lnT, s, rho,
    phi, p, q; scalars x, H, T_wall, phi_wall, s_wall, rho_wall, y_exp, B2, y_fail,
    error_estimate, tol, converged, valid, nodes, solve_seconds (with uncertainty=True also
    the band: T_wall_var_lo/hi, phi_wall_var_lo/hi, y_exp_var_lo/hi and md_err_*); texts
    closure, method, constants, wall_plane, ...; warnings.
    """
    with _Scene(scene, scene_text, dict(keys, closure=closure)) as s:
        out = _P()
        _call("gvbox_haff_solve", s.h, 1 if uncertainty else 0, ctypes.byref(out))
        return _profile(out)


def sweep(x, scene=None, closure=None, scene_text=None, **keys):
    """The scene's bed at each drive x (cm/s; a sequence), each solve continuing the last.

    Returns a Table with columns x, T_wall, phi_wall, s_wall, y_exp, error_estimate,
    converged, valid (NaN where a drive has no solution).
    """
    xs = np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=float)))
    with _Scene(scene, scene_text, dict(keys, closure=closure)) as s:
        out = _P()
        _call("gvbox_haff_sweep", s.h, xs.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
              xs.size, ctypes.byref(out))
        return _table(out)


def compare(md_dir, closures=("qi", "haff", "kinetic"), frame="lab", temperature="pooled"):
    """Each closure against every md run under md_dir, like for like (haff compare).

    closures: names among qi, haff, kinetic and cycle (a sequence or "a,b"). Returns a Table,
    one row per run and closure: run, closure, constants, error (text); N, W, f, x,
    md_phi_cell0, md_phi_cell0_sem, phi_cell0, md_T_cell0, md_T_cell0_sem, T_cell0, md_y_exp,
    md_y_exp_sem, y_exp, valid, converged.
    """
    if not isinstance(closures, str):
        closures = ",".join(closures)
    out = _P()
    _call("gvbox_haff_compare", _b(os.fspath(md_dir)), _b(closures), _b(frame),
          _b(temperature), ctypes.byref(out))
    return _table(out)


def read_md(run_dir, frame="lab", temperature="pooled"):
    """An md run's cells: columns y_lo, y, phi, phi_sem, T, T_sem; scalars x, runs, cell_h,
    phi_cell0(_sem), T_cell0(_sem), y_exp(_sem), y_cm_rest(_sem), np_over_n(_sem),
    plate_power(_sem) (erg/(cm s), NaN for runs of md before it); texts dir,
    frame, temperature, identity and scene.KEY for the keys the run set."""
    out = _P()
    _call("gvbox_md_read", _b(os.fspath(run_dir)), _b(frame), _b(temperature), ctypes.byref(out))
    return _profile(out)


def md_run(scene=None, outdir=None, jobs=None, scene_text=None, **keys):
    """Run md's protocol on the scene (as md run), write its output set into outdir (None: a
    new temporary directory, kept) and return read_md of it (its .dir says where)."""
    if outdir is None:
        outdir = tempfile.mkdtemp(prefix="gvbox-md-")
    with _Scene(scene, scene_text, keys) as s:
        _call("gvbox_md_run", s.h, _b(os.fspath(outdir)), int(jobs or 0))
    return read_md(outdir)

