"""Wing aerodynamics of the spinning vehicle: per blade element, two models (``--aero``).

Both models treat the wing load as axisymmetric and quasi-steady (paper Sec. "MuJoCo Simulation",
modelling assumptions): the total lift L (N, along body +z) and drag torque Q (N m, opposing the
spin) of all wings depend only on the spin rate ``omega`` (body z rate) and the axial velocity
``v_axial`` (body z velocity, + up = climb, which adds to the inflow through the disc). Tilt and
in-plane velocity are neglected, as in the paper.

``paper`` (the reference model of the paper's simulation)
    One uniform induced velocity ``v_i = sqrt(L / (2 rho pi R_tip^2))`` solved by the paper's
    relaxed fixed-point iteration (relaxation 0.5), scaled per element by ``1 - 0.3 (r/R_tip)^2``;
    ``phi = atan2(v_axial + v_i(r), omega r)`` only rotates lift and drag into thrust and
    tangential force; the angle of attack stays at the table's design alpha; Cl, Cd from the polars
    at ``Re = rho omega r c / mu`` and that alpha, plus induced drag ``Cd_i = Cl^2 / (pi AR e)``
    with ``AR = 2 r / c`` and ``e = 0.85``. Dynamic pressure uses ``V = omega r`` (paper Eq. lift).
    ``dT = q c (Cl cos phi - Cd_tot sin phi)``, ``dQ = r q c (Cl sin phi + Cd_tot cos phi)``.

``bemt`` (default)
    Per-element momentum balance with Prandtl tip and root loss: :func:`airfoil_tool.bem.solve_hover`
    with the geometric pitch held, ``alpha_eff = pitch - phi``, polar lookup at (Re from the
    relative wind, alpha_eff).

Post-stall model (both models, used only where a lookup falls outside the polar's converged alpha
range at that Re, and always flagged by the checks): the coefficient is blended from the value at
the edge of the converged range to the flat plate ``Cl = 2 sin a cos a``, ``Cd = 2 sin^2 a`` with
a smoothstep weight over ``POST_STALL_BLEND_DEG`` (10 deg) beyond the edge (``Cd`` never below the
edge value). Gaps inside the converged range are bridged linearly. Outside the Re range of a foil's
polars the nearest polar is used (clamped) and flagged.

Speed: the simulator does not re-solve the aerodynamics at every RK stage. :class:`WingLoadTable`
caches the converged (L, Q, v_i) on a regular (omega, v_axial) grid whose nodes are solved lazily
the first time a cell is visited, and interpolates bilinearly; the tests check it against the
direct solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airfoil_tool.errors import InputError

POST_STALL_BLEND_DEG = 10.0
OSWALD_E = 0.85
PAPER_VI_SHAPE = 0.3      # v_i(r) = v_i (1 - 0.3 (r/R_tip)^2)
PAPER_RELAX = 0.5
PAPER_TOL_M_S = 0.01      # the paper's tolerance per step; the table nodes are solved to 1e-6
MODELS = ("paper", "bemt")


# ------------------------------------------------------------------------------ geometry

@dataclass(frozen=True)
class WingGeometry:
    """Blade elements of one wing (all wings identical), SI.

    ``r_m`` are the element midpoints of ``elements`` equal strips between ``r_root_m`` and
    ``r_tip_m``; chord, alpha and pitch are interpolated linearly from the wing table; the foil of
    an element is that of the nearest table row.
    """
    r_m: np.ndarray
    dr_m: np.ndarray
    chord_m: np.ndarray
    foil: tuple[str, ...]
    alpha_rad: np.ndarray | None     # design angle of attack (paper model)
    pitch_rad: np.ndarray | None     # geometric pitch (bemt model)
    n_wings: int
    r_root_m: float
    r_tip_m: float

    @property
    def area_m2(self) -> float:
        """Planform area of all wings (m^2)."""
        return float(self.n_wings * np.sum(self.chord_m * self.dr_m))


def wing_geometry(table, n_wings: int, elements: int = 30, r_tip_m: float | None = None) -> WingGeometry:
    """Resample a wing table (DataFrame with r_m, chord_m, foil, alpha_deg and/or pitch_deg)."""
    r_tab = table["r_m"].to_numpy(dtype=float)
    if len(r_tab) < 1:
        raise InputError("wing table has no rows")
    r_root = float(r_tab[0])
    r_tip = float(r_tip_m) if r_tip_m else float(r_tab[-1])
    if not r_tip > r_root:
        raise InputError(f"wing tip radius {r_tip:g} m must exceed the root radius {r_root:g} m")
    edges = np.linspace(r_root, r_tip, int(elements) + 1)
    r = 0.5 * (edges[1:] + edges[:-1])
    dr = np.diff(edges)

    def interp(col):
        if col not in table.columns:
            return None
        y = table[col].to_numpy(dtype=float)
        if not np.all(np.isfinite(y)):
            return None
        return np.interp(r, r_tab, y)

    chord = interp("chord_m")
    alpha = interp("alpha_deg")
    pitch = interp("pitch_deg")
    foils = [str(f) for f in table["foil"]]
    nearest = np.abs(r[:, None] - r_tab[None, :]).argmin(axis=1)
    return WingGeometry(r_m=r, dr_m=dr, chord_m=chord, foil=tuple(foils[i] for i in nearest),
                        alpha_rad=None if alpha is None else np.radians(alpha),
                        pitch_rad=None if pitch is None else np.radians(pitch),
                        n_wings=int(n_wings), r_root_m=r_root, r_tip_m=r_tip)


# ------------------------------------------------------------------------- coefficients

def _smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def resolve_wing_foil(polars, name: str) -> str:
    """The PolarSet display name of a wing-table foil id (the foil-id rule); an InputError that
    names the wing foil when the polars have no such foil."""
    try:
        return polars.resolve(name)
    except InputError as err:
        raise InputError(f"wing foil '{name}' has no polar: {err.message}") from None


class CoeffTable:
    """Fast (Re, alpha) -> (Cl, Cd) lookup per blade element, with the post-stall extension.

    Built once from a PolarSet (anything with ``resolve(foil)`` and ``polars_for(foil)``): every
    fixed-Re polar of each foil is resampled on a regular alpha grid over [-180, 180] deg (step
    0.1 deg), inside its converged range by linear interpolation of the polar points and outside
    by the post-stall blend. Lookups are then bilinear in (Re, alpha) on plain arrays.
    """

    STEP_DEG = 0.1

    def __init__(self, polars, station_foils):
        if polars is None:
            raise InputError("the wings need polars (give --polars PATH)")
        cache: dict[str, str] = {}
        names = [cache.setdefault(f, resolve_wing_foil(polars, f)) if f not in cache else cache[f]
                 for f in station_foils]
        self.foils = sorted(set(names))
        self.station_foil = tuple(names)
        self.grid = np.arange(-180.0, 180.0 + 1e-9, self.STEP_DEG)
        self._per = {}
        for f in self.foils:
            pols = polars.polars_for(f)
            if not pols:
                raise InputError(f"foil '{f}' has no fixed-Re polar with data")
            re = np.array([p.re for p in pols], float)
            cl = np.empty((len(pols), self.grid.size))
            cd = np.empty_like(cl)
            lo = np.empty(len(pols))
            hi = np.empty(len(pols))
            for j, p in enumerate(pols):
                cl[j], cd[j], lo[j], hi[j] = self._extend(p)
            idx = np.array([i for i, n in enumerate(names) if n == f], int)
            self._per[f] = (idx, re, cl, cd, lo, hi)

    def _extend(self, polar):
        d = polar.data
        a = d["alpha_deg"].to_numpy(float)
        ok = np.isfinite(d["cl"].to_numpy(float)) & np.isfinite(d["cd"].to_numpy(float))
        a, cl_p, cd_p = a[ok], d["cl"].to_numpy(float)[ok], d["cd"].to_numpy(float)[ok]
        if a.size < 2:
            raise InputError(f"polar of {polar.foil} at Re {polar.re:g} has fewer than 2 points")
        g = self.grid
        lo, hi = float(a[0]), float(a[-1])
        cl = np.interp(g, a, cl_p)
        cd = np.interp(g, a, cd_p)
        gr = np.radians(g)
        cl_fp = 2.0 * np.sin(gr) * np.cos(gr)
        cd_fp = 2.0 * np.sin(gr) ** 2
        above = g > hi
        w = _smoothstep((g - hi) / POST_STALL_BLEND_DEG)
        cl = np.where(above, (1 - w) * cl_p[-1] + w * cl_fp, cl)
        cd = np.where(above, (1 - w) * cd_p[-1] + w * np.maximum(cd_fp, cd_p[-1]), cd)
        below = g < lo
        w = _smoothstep((lo - g) / POST_STALL_BLEND_DEG)
        cl = np.where(below, (1 - w) * cl_p[0] + w * cl_fp, cl)
        cd = np.where(below, (1 - w) * cd_p[0] + w * np.maximum(cd_fp, cd_p[0]), cd)
        return cl, np.maximum(cd, 0.0), lo, hi

    def _bracket(self, re_nodes, re):
        n = re_nodes.size
        if n == 1:
            z = np.zeros(re.shape, int)
            return z, z, np.zeros(re.shape)
        rc = np.clip(re, re_nodes[0], re_nodes[-1])
        j0 = np.clip(np.searchsorted(re_nodes, rc, side="right") - 1, 0, n - 2)
        w = (rc - re_nodes[j0]) / (re_nodes[j0 + 1] - re_nodes[j0])
        return j0, j0 + 1, w

    def __call__(self, re, alpha_rad, flags: bool = False):
        """Cl, Cd for arrays shaped (..., n_elements); with ``flags`` also (alpha_ok, re_ok)."""
        re = np.asarray(re, float)
        al = np.degrees(np.asarray(alpha_rad, float))
        re, al = np.broadcast_arrays(re, al)
        cl = np.empty(re.shape)
        cd = np.empty(re.shape)
        a_ok = np.empty(re.shape, bool)
        r_ok = np.empty(re.shape, bool)
        g0, st = self.grid[0], self.STEP_DEG
        ng = self.grid.size
        for f, (idx, R, CL, CD, LO, HI) in self._per.items():
            rr = re[..., idx]
            aa = al[..., idx]
            j0, j1, w = self._bracket(R, rr)
            x = (np.clip(aa, -180.0, 180.0) - g0) / st
            i0 = np.clip(np.floor(x).astype(int), 0, ng - 2)
            t = x - i0
            for out, T in ((cl, CL), (cd, CD)):
                v0 = T[j0, i0] * (1 - t) + T[j0, i0 + 1] * t
                v1 = T[j1, i0] * (1 - t) + T[j1, i0 + 1] * t
                out[..., idx] = (1 - w) * v0 + w * v1
            if flags:
                lo = (1 - w) * LO[j0] + w * LO[j1]
                hi = (1 - w) * HI[j0] + w * HI[j1]
                a_ok[..., idx] = (aa >= lo - 1e-9) & (aa <= hi + 1e-9)
                r_ok[..., idx] = (rr >= R[0] * (1 - 1e-9)) & (rr <= R[-1] * (1 + 1e-9))
        if flags:
            return cl, cd, a_ok, r_ok
        return cl, cd

    def re_range(self, foil: str) -> tuple[float, float]:
        R = self._per[foil][1]
        return float(R[0]), float(R[-1])


# ------------------------------------------------------------------------------ models

@dataclass
class ElementLoads:
    """Direct solution of a wing model at one (omega, v_axial); arrays per element, SI."""
    lift_N: float
    torque_Nm: float
    v_i_m_s: float                 # paper: the uniform v_i; bemt: annulus-weighted mean
    r_m: np.ndarray
    re: np.ndarray
    alpha_rad: np.ndarray
    phi_rad: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    alpha_ok: np.ndarray
    re_ok: np.ndarray
    dT_dr_N_per_m: np.ndarray      # per wing
    dQ_dr_Nm_per_m: np.ndarray     # per wing


class WingModel:
    """The wing aerodynamics of one vehicle for one model (``paper`` or ``bemt``).

    ``solve(omega, v_axial)`` gives :class:`ElementLoads`; ``solve_many(omegas, vs)`` gives the
    (L, Q, v_i) arrays for many states (used to fill :class:`WingLoadTable`).
    """

    def __init__(self, geom: WingGeometry, polars, model: str = "bemt", rho: float = 1.225,
                 mu: float = 1.81e-5, coeffs: CoeffTable | None = None):
        if model not in MODELS:
            raise InputError(f"unknown aero model '{model}' (known: {', '.join(MODELS)})",
                             option="--aero")
        self.geom, self.model, self.rho, self.mu = geom, model, float(rho), float(mu)
        self.coeffs = coeffs if coeffs is not None else CoeffTable(polars, geom.foil)
        if model == "paper" and geom.alpha_rad is None:
            raise InputError("the paper model needs an alpha_deg column in the wing table",
                             option="--aero")
        if model == "bemt" and geom.pitch_rad is None:
            raise InputError("the bemt model needs pitch_deg in the wing table (or alpha_deg to "
                             "derive it)", option="--aero")

    # -- paper model, vectorized over states ------------------------------------------------
    def _paper(self, omega, v_axial, tol=1e-6, v0=None, max_iter=500):
        g = self.geom
        om = np.abs(np.asarray(omega, float))[..., None]
        va = np.asarray(v_axial, float)[..., None]
        r, c, dr = g.r_m, g.chord_m, g.dr_m
        V = om * r
        re = self.rho * V * c / self.mu
        alpha = np.broadcast_to(g.alpha_rad, re.shape)
        cl, cd, a_ok, r_ok = self.coeffs(np.maximum(re, 1.0), alpha, flags=True)
        cd_tot = cd + cl ** 2 / (math.pi * (2 * r / c) * OSWALD_E)
        q = 0.5 * self.rho * V ** 2 * c
        shape = 1.0 - PAPER_VI_SHAPE * (r / g.r_tip_m) ** 2
        area = math.pi * g.r_tip_m ** 2
        B = g.n_wings
        vi = np.zeros(om.shape) if v0 is None else np.broadcast_to(np.asarray(v0, float)[..., None],
                                                                    om.shape).copy()

        def loads(vi):
            phi = np.arctan2(va + vi * shape, V)
            s, co = np.sin(phi), np.cos(phi)
            dT = q * (cl * co - cd_tot * s)
            dQ = q * (cl * s + cd_tot * co) * r
            return phi, dT, dQ, B * np.sum(dT * dr, axis=-1, keepdims=True)

        for _ in range(max_iter):
            _, _, _, L = loads(vi)
            target = np.sqrt(np.maximum(L, 0.0) / (2 * self.rho * area))
            step = PAPER_RELAX * (target - vi)
            vi = vi + step
            if np.all(np.abs(step) < tol):
                break
        phi, dT, dQ, L = loads(vi)
        Q = B * np.sum(dQ * dr, axis=-1)
        return dict(L=L[..., 0], Q=Q, vi=vi[..., 0], re=re, alpha=alpha, phi=phi, cl=cl,
                    cd=cd_tot, a_ok=a_ok, r_ok=r_ok, dT=dT, dQ=dQ)

    def _bemt(self, omega, v_axial):
        from airfoil_tool.bem import solve_hover

        g = self.geom
        res = solve_hover(g.r_m, g.chord_m, abs(float(omega)), g.n_wings, g.r_root_m, g.r_tip_m,
                          self.coeffs, pitch_rad=g.pitch_rad, v_axial_m_s=float(v_axial),
                          rho=self.rho, mu=self.mu, tol=1e-8)
        return res

    def solve(self, omega: float, v_axial: float = 0.0) -> ElementLoads:
        """Direct solution at one state (loads of all wings; torque opposes the spin)."""
        if self.model == "paper":
            d = self._paper(np.array(float(omega)), np.array(float(v_axial)))
            return ElementLoads(lift_N=float(d["L"]), torque_Nm=float(d["Q"]), v_i_m_s=float(d["vi"]),
                                r_m=self.geom.r_m, re=d["re"], alpha_rad=np.asarray(d["alpha"]),
                                phi_rad=d["phi"], cl=d["cl"], cd=d["cd"], alpha_ok=d["a_ok"],
                                re_ok=d["r_ok"], dT_dr_N_per_m=d["dT"], dQ_dr_Nm_per_m=d["dQ"])
        res = self._bemt(omega, v_axial)
        _, _, a_ok, r_ok = self.coeffs(res.re, res.alpha_rad, flags=True)
        return ElementLoads(lift_N=res.thrust_N, torque_Nm=res.torque_Nm, v_i_m_s=res.mean_v_i_m_s,
                            r_m=res.r_m, re=res.re, alpha_rad=res.alpha_rad, phi_rad=res.phi_rad,
                            cl=res.cl, cd=res.cd, alpha_ok=a_ok, re_ok=r_ok,
                            dT_dr_N_per_m=res.dT_dr_N_per_m, dQ_dr_Nm_per_m=res.dQ_dr_Nm_per_m)

    def solve_many(self, omegas, vs):
        """(L, Q, v_i) arrays for states (omegas[k], vs[k])."""
        omegas = np.asarray(omegas, float)
        vs = np.asarray(vs, float)
        if self.model == "paper":
            d = self._paper(omegas, vs)
            return d["L"], d["Q"], d["vi"]
        out = np.array([[r.thrust_N, r.torque_Nm, r.mean_v_i_m_s]
                        for r in (self._bemt(o, v) for o, v in zip(omegas, vs))]).reshape(-1, 3)
        return out[:, 0], out[:, 1], out[:, 2]


class WingLoadTable:
    """Lazily filled bilinear table of (L, Q, v_i) over (|omega|, v_axial).

    Nodes at ``omega = i*d_omega`` (i >= 0) and ``v = j*d_v``; a cell's four corners are solved
    (via ``model.solve_many``) the first time the cell is visited. Calls cost a few microseconds
    of plain Python. The torque returned opposes the spin: ``Mz = -sign(omega) Q``.
    States outside ``|v| <= v_max`` are clamped to the edge (counted in ``clamped``).
    """

    def __init__(self, model: WingModel, d_omega: float = 0.25, d_v: float = 0.1,
                 omega_max: float = 60.0, v_max: float = 10.0):
        self.model = model
        self.dw = float(d_omega)
        self.dv = float(d_v)
        self.iw_max = int(math.ceil(omega_max / d_omega))
        self.jv_max = int(math.ceil(v_max / d_v))
        self.nodes: dict[tuple[int, int], tuple[float, float, float]] = {}
        self.cells: dict[tuple[int, int], tuple] = {}
        self.clamped = 0

    def _fill(self, i: int, j: int):
        need = [(a, b) for a in (i, i + 1) for b in (j, j + 1) if (a, b) not in self.nodes]
        if need:
            om = [a * self.dw for a, _ in need]
            vv = [b * self.dv for _, b in need]
            L, Q, vi = self.model.solve_many(om, vv)
            for k, key in enumerate(need):
                self.nodes[key] = (float(L[k]), float(Q[k]), float(vi[k]))
        n00, n01 = self.nodes[(i, j)], self.nodes[(i, j + 1)]
        n10, n11 = self.nodes[(i + 1, j)], self.nodes[(i + 1, j + 1)]
        cell = tuple(x for k in range(3) for x in (n00[k], n10[k] - n00[k], n01[k] - n00[k],
                                                   n11[k] - n10[k] - n01[k] + n00[k]))
        self.cells[(i, j)] = cell
        return cell

    def __call__(self, omega: float, v_axial: float):
        """(L N, Mz N m, v_i m/s) at spin rate ``omega`` (rad/s) and climb speed ``v_axial`` (m/s)."""
        w = omega if omega >= 0.0 else -omega
        x = w / self.dw
        y = v_axial / self.dv
        i = int(x)
        if i >= self.iw_max:
            i = self.iw_max - 1
            x = float(self.iw_max)
            self.clamped += 1
        j = math.floor(y)
        if j < -self.jv_max or j >= self.jv_max:
            j = -self.jv_max if j < -self.jv_max else self.jv_max - 1
            y = min(max(y, -self.jv_max), self.jv_max)
            self.clamped += 1
        c = self.cells.get((i, j))
        if c is None:
            c = self._fill(i, j)
        tx = x - i
        ty = y - j
        txy = tx * ty
        L = c[0] + c[1] * tx + c[2] * ty + c[3] * txy
        Q = c[4] + c[5] * tx + c[6] * ty + c[7] * txy
        vi = c[8] + c[9] * tx + c[10] * ty + c[11] * txy
        return L, (-Q if omega >= 0.0 else Q), vi


def derive_pitch(table, polars, n_wings: int, omega_rad_s: float, rho: float = 1.225,
                 mu: float = 1.81e-5, r_tip_m: float | None = None):
    """Geometric pitch (deg) per table row: alpha + phi from a hover BEM at ``omega_rad_s`` with
    the angle of attack held (the planform rule; Re from omega r), solved on 60 elements and
    interpolated back to the table rows; a row at the tip takes the inflow angle of the row inboard
    of it (the tip-loss inflow there would twist the tip to 60+ deg). Returns a new DataFrame with
    ``pitch_deg`` and ``phi_deg``."""
    from airfoil_tool.bem import solve_hover

    df = table.copy()
    r = df["r_m"].to_numpy(float)
    geom = wing_geometry(df.assign(pitch_deg=0.0), n_wings, elements=60, r_tip_m=r_tip_m)
    coeffs = CoeffTable(polars, geom.foil)
    res = solve_hover(geom.r_m, geom.chord_m, omega_rad_s, n_wings, geom.r_root_m, geom.r_tip_m,
                      coeffs, alpha_rad=geom.alpha_rad, rho=rho, mu=mu, re_speed="omega_r")
    # back to the table rows. A row at the tip would take the tip-loss inflow (phi -> 60+ deg as
    # F -> 0) and twist the tip absurdly; it takes the inflow angle of the row inboard of it instead.
    phi = np.interp(r, geom.r_m, np.degrees(res.phi_rad))
    if len(r) >= 2 and r[-1] >= geom.r_tip_m - 1e-9:
        phi[-1] = phi[-2]
    df["phi_deg"] = phi
    df["pitch_deg"] = df["alpha_deg"].to_numpy(float) + phi
    return df
