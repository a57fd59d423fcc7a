#!/usr/bin/env python3
"""Generate golden-test fixtures for the haptex LTI / control crates.

What it writes
--------------
Into ``crates/haptex-lti/tests/fixtures/``:

* ``filters.json``   analog low-pass prototypes (butter, cheby1, cheby2,
  bessel, ellip; ``analog=True``): zpk, b/a and the frequency response
  (``scipy.signal.freqs_zpk``) on 200 log-spaced points wn/100 .. wn*100.
* ``tf_ops.json``    series / parallel / feedback of transfer-function pairs
  (``control.tf``), poles, zeros, DC gain and frequency response of G1.
* ``roots.json``     ``numpy.roots`` of a set of real polynomials.
* ``margins.json``   ``control.stability_margins`` (worst + all crossings).
* ``bandwidth.json`` ``control.bandwidth`` of closed-loop systems.
* ``c2d.json``       ``control.sample_system`` (tustin, prewarped tustin, zoh).
* ``step.json``      ``control.step_response`` (continuous and discrete).
* ``lfilter.json``   ``scipy.signal.lfilter`` and ``scipy.signal.tf2sos``.

Into ``crates/haptex-control/tests/fixtures/``:

* ``design_pc.json`` an independent python-control computation of the
  haptic-device velocity/force controller design (continuous and discrete
  margins, bandwidths, robustness sweep over the finger stiffness K_u).

Conventions
-----------
* Polynomial coefficient arrays are in DESCENDING powers (numpy convention),
  of ``s`` for continuous systems and of ``z`` for discrete ones.
* Frequencies are in rad/s unless the key ends in ``_hz``.
* Complex numbers are always split into ``<name>_re`` / ``<name>_im`` arrays.
* Non-finite values (inf, nan) are written as JSON ``null``.
* Every file starts with ``"generator": {"scipy", "control", "numpy"}``.
* Continuous num/den pairs that come from transfer-function arithmetic are
  normalised so that ``den[0] == 1``; common factors are NOT cancelled.
* Root lists (poles, zeros, numpy.roots) are stored in the order the
  generating library returned them; compare them as multisets.

python-control conventions recorded here (v0.10.2)
---------------------------------------------------
* ``stability_margins(sys)`` (returnall=False) does not return "the minimum
  gain margin" literally: among all phase crossings it returns the one whose
  gain margin is closest to 0 dB (minimum ``|log(gm)|``), and among all gain
  crossings the one with the smallest ``|pm|``.  No crossing -> gm/pm = inf
  and the frequency = nan (here: null).
* The phase margin is ``mod(angle(L(jw)) [deg], 360) - 180`` which lies in
  [-180, 180); i.e. "180 + phase" with the phase wrapped, not an unwrapped
  phase.
* ``wcg`` in this file = python-control ``wpc`` (phase crossover, where the
  gain margin is measured); ``wcp`` = python-control ``wgc`` (gain crossover,
  where the phase margin is measured).
* For discrete systems only crossings with 0 <= w < pi/dt are considered.
  For discrete TFs the default method='best' silently switches to an
  interpolated FRD evaluation when ||num(z)num(1/z)|| < 1e-4
  ||den(z)den(1/z)||; method='poly' keeps every root whose modulus is
  within eps^(1/N) of 1 (~0.2 for N ~ 25), which yields spurious crossings
  for high-order loops (see design_pc.json "poly_method_unreliable").
* A zero of L at s = 0 (L(0) = 0) is reported as a phase crossing at
  w = 0 with gm = inf (null here).
* np.unwrap on a 200-point grid is not always the continuous phase
  (ellip N=8, rp=0.5, rs=40: a high-Q pole pair turns the phase by more than
  180 deg between two samples); such cases are flagged in filters.json.

Design notes (design_pc.json)
-----------------------------
* No control.minreal is used: the loops are assembled as explicit
  polynomials with the exact algebraic cancellations (a1, D, z^-1, common
  ZOH denominator), giving an order-10 continuous force loop (the naive
  python-control product is order 19) and discrete loops of order 9
  (velocity, with F_V2d = 1) and 12 (force).
* F_V2 (500 Hz) prewarped at its own cut-off with T = 1 ms sits exactly at
  Nyquist; python-control then returns (z+1)/(z+1), which is cancelled to
  F_V2d = 1.  A variant with plain Tustin for F_V2 is also written.
* All margins are cross-checked against a dense-grid + brentq evaluation
  of the loop built factor by factor (printed to stdout).

How to run
----------
From the repository root::

    python3 scripts/gen_lti_fixtures.py

Generated with scipy 1.17.1, python-control 0.10.2, numpy 2.4.6 (the exact
versions used are also written into every file).  The script is
deterministic (fixed random seeds).  It prints cross-checks (dense-grid
margins etc.) to stdout.
"""

import json
import math
import os
import sys
import warnings

import numpy as np
import scipy
import scipy.optimize as opt
import scipy.signal as sig
import control as ct

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir))
LTI_DIR = os.path.join(ROOT, "crates", "haptex-lti", "tests", "fixtures")
CTRL_DIR = os.path.join(ROOT, "crates", "haptex-control", "tests", "fixtures")

GENERATOR = {
    "scipy": scipy.__version__,
    "control": ct.__version__,
    "numpy": np.__version__,
}

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------
# JSON helpers
# ----------------------------------------------------------------------------

def fnum(x):
    """Python float, or None for inf/nan."""
    if x is None:
        return None
    if isinstance(x, (complex, np.complexfloating)):
        raise TypeError("complex value must be split into _re/_im")
    x = float(x)
    if not math.isfinite(x):
        return None
    return x


def farr(a):
    """List of Python floats (None for non-finite)."""
    a = np.asarray(a)
    if np.iscomplexobj(a):
        raise TypeError("complex array must be split into _re/_im")
    return [fnum(v) for v in a.ravel()]


def carr(prefix, a):
    """Split a complex array into {prefix_re: [...], prefix_im: [...]}."""
    a = np.asarray(a, dtype=complex).ravel()
    return {prefix + "_re": farr(a.real), prefix + "_im": farr(a.imag)}


def check_clean(obj, path="$"):
    """Assert the object tree contains only JSON-safe finite values."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            check_clean(v, path + "." + str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            check_clean(v, "%s[%d]" % (path, i))
    elif isinstance(obj, bool) or obj is None or isinstance(obj, str):
        pass
    elif isinstance(obj, int):
        pass
    elif isinstance(obj, float):
        if not math.isfinite(obj):
            raise ValueError("non-finite float at " + path)
    else:
        raise TypeError("bad type %r at %s" % (type(obj), path))


def write_json(directory, name, payload):
    os.makedirs(directory, exist_ok=True)
    data = {"generator": GENERATOR}
    data.update(payload)
    check_clean(data)
    path = os.path.join(directory, name)
    with open(path, "w") as fh:
        json.dump(data, fh, indent=1, allow_nan=False)
        fh.write("\n")
    # reload to make sure it parses
    with open(path) as fh:
        json.load(fh)
    print("wrote %-60s %8d bytes" % (os.path.relpath(path, ROOT),
                                     os.path.getsize(path)))
    return path


# ----------------------------------------------------------------------------
# transfer-function helpers
# ----------------------------------------------------------------------------

def tfnd(sys_):
    """(num, den) float arrays of a SISO control.TransferFunction."""
    return (np.asarray(sys_.num[0][0], dtype=float),
            np.asarray(sys_.den[0][0], dtype=float))


def strip_leading_zeros(p):
    p = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.nonzero(p)[0]
    if len(nz) == 0:
        return np.array([0.0])
    return p[nz[0]:]


def normalise(num, den):
    """Divide num and den by den[0] (leading zeros of num removed)."""
    num = strip_leading_zeros(num)
    den = strip_leading_zeros(den)
    return num / den[0], den / den[0]


def nd_json(num, den, normalise_den=True):
    if normalise_den:
        num, den = normalise(num, den)
    return {"num": farr(num), "den": farr(den)}


def tf_json(sys_):
    return nd_json(*tfnd(sys_))


def pad_to(p, n):
    p = np.asarray(p, dtype=float)
    if len(p) > n:
        raise ValueError("polynomial longer than target length")
    return np.concatenate([np.zeros(n - len(p)), p])


def pmul(*ps):
    out = np.array([1.0])
    for p in ps:
        out = np.polymul(out, np.asarray(p, dtype=float))
    return out


def evalc(num, den, w):
    s = 1j * np.asarray(w, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def evald(num, den, w, dt):
    z = np.exp(1j * np.asarray(w, dtype=float) * dt)
    return np.polyval(num, z) / np.polyval(den, z)


# ----------------------------------------------------------------------------
# 1. filters.json
# ----------------------------------------------------------------------------

def design_filter(family, order, wn, rp=None, rs=None, norm=None, output="zpk"):
    if family == "butter":
        return sig.butter(order, wn, analog=True, output=output)
    if family == "cheby1":
        return sig.cheby1(order, rp, wn, analog=True, output=output)
    if family == "cheby2":
        return sig.cheby2(order, rs, wn, analog=True, output=output)
    if family == "bessel":
        return sig.bessel(order, wn, analog=True, output=output, norm=norm)
    if family == "ellip":
        return sig.ellip(order, rp, rs, wn, analog=True, output=output)
    raise ValueError(family)


def factor_phase(z, p, k, w):
    """Phase as sum of per-factor angles (continuous through jw-axis zeros)."""
    s = 1j * w
    ph = np.full(w.shape, np.angle(k))
    for zi in z:
        ph = ph + np.angle(s - zi)
    for pi_ in p:
        ph = ph - np.angle(s - pi_)
    return ph


def gen_filters():
    specs = []
    for n in range(1, 9):
        specs.append(dict(family="butter", order=n))
    for rp in (0.5, 1.0, 3.0):
        for n in range(1, 9):
            specs.append(dict(family="cheby1", order=n, rp=rp))
    for rs in (20.0, 40.0):
        for n in range(1, 9):
            specs.append(dict(family="cheby2", order=n, rs=rs))
    for norm in ("phase", "mag", "delay"):
        for n in range(1, 9):
            specs.append(dict(family="bessel", order=n, norm=norm))
    for rp, rs in ((0.5, 40.0), (1.0, 30.0), (3.0, 60.0)):
        for n in range(1, 9):
            specs.append(dict(family="ellip", order=n, rp=rp, rs=rs))
    for s in specs:
        s["wn"] = 1.0
    w596 = TWO_PI * 59.6
    specs += [
        dict(family="butter", order=4, wn=w596),
        dict(family="cheby1", order=3, rp=1.0, wn=w596),
        dict(family="cheby2", order=4, rs=30.0, wn=w596),
        dict(family="bessel", order=3, norm="phase", wn=w596),
        dict(family="ellip", order=4, rp=1.0, rs=40.0, wn=w596),
    ]

    cases = []
    max_phase_dev = 0.0
    min_unwrap_margin = math.inf
    n_mismatch = 0
    for s in specs:
        fam, n, wn = s["family"], s["order"], s["wn"]
        rp, rs, norm = s.get("rp"), s.get("rs"), s.get("norm")
        z, p, k = design_filter(fam, n, wn, rp, rs, norm, "zpk")
        b, a = design_filter(fam, n, wn, rp, rs, norm, "ba")
        w = np.logspace(math.log10(wn / 100.0), math.log10(wn * 100.0), 200)
        w, h = sig.freqs_zpk(z, p, k, worN=w)
        with np.errstate(divide="ignore"):
            mag_db = 20.0 * np.log10(np.abs(h))
        phase = np.unwrap(np.angle(h))
        # cross-check: the unwrapped phase equals the sum of factor angles
        # (at jw-axis zeros the phase jumps by +180 deg)
        fph = factor_phase(z, p, k, w)
        dev = float(np.max(np.abs(phase - fph)))
        raw = np.abs(np.diff(np.angle(h)))
        min_unwrap_margin = min(min_unwrap_margin,
                                float(np.min(np.abs(raw - math.pi))))
        extra = {"unwrap_matches_factor_phase": bool(dev < 1e-9)}
        if dev >= 1e-9:
            # the sampled grid is too coarse for np.unwrap near a high-Q
            # pole pair (phase drops by > 180 deg between two samples);
            # record the continuous per-factor phase as well
            extra["phase_factor_deg"] = farr(np.degrees(fph))
            n_mismatch += 1
            print("filters: %s N=%d rp=%s rs=%s wn=%g: np.unwrap differs "
                  "from continuous factor phase by up to %.1f deg"
                  % (fam, n, rp, rs, wn, math.degrees(dev)))
        else:
            max_phase_dev = max(max_phase_dev, dev)
        cases.append({
            "family": fam,
            "order": n,
            "rp_db": fnum(rp),
            "rs_db": fnum(rs),
            "bessel_norm": norm,
            "wn": fnum(wn),
            **carr("z", z),
            **carr("p", p),
            "k": fnum(k),
            "b": farr(b),
            "a": farr(a),
            "w": farr(w),
            "mag_db": farr(mag_db),
            "phase_deg": farr(np.degrees(phase)),
            **extra,
        })
    print("filters: %d cases, %d with unwrap != factor phase, otherwise max "
          "|unwrap - factor phase| = %.3e rad; min | |dphi| - pi | = %.3e"
          % (len(cases), n_mismatch, max_phase_dev, min_unwrap_margin))
    write_json(LTI_DIR, "filters.json", {
        "notes": "scipy.signal <family>(..., analog=True); zpk from "
                 "output='zpk', b/a from output='ba'; response from "
                 "freqs_zpk on 200 log-spaced points wn/100..wn*100; "
                 "phase_deg = degrees(np.unwrap(np.angle(h))), starting near "
                 "0 at low frequency (at jw-axis zeros of cheby2/ellip the "
                 "phase jumps by +180 deg, identical to summing per-factor "
                 "angles). unwrap_matches_factor_phase is false where the "
                 "200-point grid is too coarse for np.unwrap (phase of a "
                 "high-Q pole pair drops > 180 deg between two samples); "
                 "those cases also carry phase_factor_deg, the continuous "
                 "phase = angle(k) + sum angle(jw - z_i) - sum angle(jw - "
                 "p_i).",
        "cases": cases,
    })


# ----------------------------------------------------------------------------
# 2. tf_ops.json
# ----------------------------------------------------------------------------

def gen_tf_ops():
    pairs = [
        ("first_order_pair", ([1.0], [1.0, 1.0]), ([2.0], [1.0, 3.0])),
        ("second_with_zero", ([1.0, 2.0], [1.0, 2.0, 5.0]),
         ([10.0], [1.0, 10.0])),
        ("pole_at_origin", ([1.0], [1.0, 1.0, 0.0]),
         ([1.0, 0.5], [1.0, 5.0])),
        ("nonminimum_phase_zero", ([-1.0, 1.0], [1.0, 5.0, 6.0]),
         ([5.0], [1.0, 5.0])),
        ("third_order", ([1.0, 0.4, 4.0], [1.0, 3.0, 4.0, 2.0]),
         ([2.0, 1.0], [1.0, 1.0, 1.0])),
        ("fourth_order_butter", ([4.0],
                                 [1.0, 2.613125929752753, 3.414213562373095,
                                  2.613125929752753, 1.0]),
         ([1.0, 1.0], [1.0, 0.2, 1.0])),
        ("nonmonic_den", ([3.0, 1.5], [2.0, 3.0, 1.0]),
         ([0.5, 1.0], [4.0, 1.0])),
        ("nmp_third_order", (list(2.0 * np.polymul([1.0, -3.0], [1.0, 1.0])),
                             list(np.polymul([1.0, 2.0], [1.0, 1.0, 4.0]))),
         ([0.5, 1.0], [1.0, 4.0])),
        ("double_integrator", ([10.0, 1.0], [1.0, 10.0, 0.0, 0.0]),
         ([1.0, 1.0], [0.1, 1.0])),
    ]
    w = np.logspace(-2, 2, 30)
    cases = []
    for name, (n1, d1), (n2, d2) in pairs:
        g1 = ct.tf(np.asarray(n1, float), np.asarray(d1, float))
        g2 = ct.tf(np.asarray(n2, float), np.asarray(d2, float))
        ser = ct.series(g1, g2)
        par = ct.parallel(g1, g2)
        fbn = ct.feedback(g1, g2)
        fbp = ct.feedback(g1, g2, sign=1)
        # orders add (no cancellation)
        o1 = len(tfnd(g1)[1]) - 1
        o2 = len(tfnd(g2)[1]) - 1
        for s_ in (ser, par, fbn, fbp):
            assert len(tfnd(s_)[1]) - 1 == o1 + o2, name
        poles = ct.poles(g1)
        zeros = ct.zeros(g1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            dc = ct.dcgain(g1)
        resp = g1(1j * w)
        # cross-check with direct polynomial evaluation
        nn, dd = normalise(*tfnd(g1))
        assert np.allclose(resp, evalc(nn, dd, w), rtol=1e-12, atol=0)
        cases.append({
            "name": name,
            "g1": tf_json(g1),
            "g2": tf_json(g2),
            "series": tf_json(ser),
            "parallel": tf_json(par),
            "feedback_neg": tf_json(fbn),
            "feedback_pos": tf_json(fbp),
            **carr("g1_poles", poles),
            **carr("g1_zeros", zeros),
            "g1_dcgain": fnum(np.real(dc)),
            "w": farr(w),
            **carr("g1_resp", resp),
        })
    print("tf_ops: %d cases" % len(cases))
    write_json(LTI_DIR, "tf_ops.json", {
        "notes": "control.tf; series=control.series(g1,g2), "
                 "parallel=control.parallel(g1,g2), "
                 "feedback_neg=control.feedback(g1,g2) = g1/(1+g1 g2), "
                 "feedback_pos=control.feedback(g1,g2,sign=+1) = "
                 "g1/(1-g1 g2). Every num/den normalised to den[0]==1, "
                 "no common-factor cancellation. g1_dcgain null if infinite.",
        "cases": cases,
    })


# ----------------------------------------------------------------------------
# 3. roots.json
# ----------------------------------------------------------------------------

def reverse_bessel(n):
    """Reverse Bessel polynomial theta_n(s), descending powers, monic."""
    return [float(math.factorial(n + k)
                  // (math.factorial(n - k) * math.factorial(k) * 2 ** k))
            for k in range(n + 1)]


def gen_roots():
    rng = np.random.default_rng(20240613)
    polys = []
    for deg in (2, 3, 4, 5, 6, 7, 8, 10, 12):
        c = rng.standard_normal(deg + 1)
        polys.append(("random_deg%d" % deg, c))
    polys.append(("double_root", np.poly([-1.0, -1.0, -3.0])))
    polys.append(("triple_root", np.poly([-1.0, -1.0, -1.0, -2.0])))
    polys.append(("spread_1e-3_1e3",
                  np.poly([-1e-3, -1e-2, -1e-1, -1.0, -10.0, -100.0, -1e3])))
    polys.append(("imaginary_pairs",
                  pmul([1.0, 0.0, 1.0], [1.0, 0.0, 4.0], [1.0, 0.0, 9.0])))
    polys.append(("reverse_bessel_5", np.array(reverse_bessel(5))))
    polys.append(("reverse_bessel_10", np.array(reverse_bessel(10))))
    cases = []
    for name, c in polys:
        c = np.real(np.asarray(c, dtype=complex)).astype(float)
        r = np.roots(c)
        cases.append({"name": name, "coeffs": farr(c), **carr("roots", r)})
    print("roots: %d cases" % len(cases))
    write_json(LTI_DIR, "roots.json", {
        "notes": "numpy.roots (companion-matrix eigenvalues); roots in numpy "
                 "order, compare as multisets; multiple roots are only "
                 "accurate to ~eps^(1/m).",
        "cases": cases,
    })


# ----------------------------------------------------------------------------
# margin helpers (+ dense-grid cross-check)
# ----------------------------------------------------------------------------

def pc_margins(sys_, method="best"):
    """Worst and all margins from python-control (with fallback warning
    capture). Returns dict with the fixture fields."""
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always")
        gm, pm, sm, wpc, wgc, wms = ct.stability_margins(sys_, method=method)
        GM, PM, SM, W180, WC, WS = ct.stability_margins(
            sys_, returnall=True, method=method)
    msgs = [str(x.message) for x in wlist]
    fell_back = any("Falling back" in m for m in msgs)
    with np.errstate(divide="ignore"):
        gm_db = 20.0 * np.log10(gm) if np.isfinite(gm) and gm > 0 else None
        all_gm_db = [20.0 * np.log10(g) if np.isfinite(g) and g > 0 else None
                     for g in np.atleast_1d(GM)]
    return {
        "gm_db": fnum(gm_db),
        "pm_deg": fnum(pm),
        "wcg": fnum(wpc),
        "wcp": fnum(wgc),
        "sm": fnum(sm),
        "wms": fnum(wms),
        "all_phase_crossings": farr(W180),
        "all_gain_crossings": farr(WC),
        "all_gm_db": [fnum(v) for v in all_gm_db],
        "all_pm_deg": farr(PM),
        "_fell_back_to_frd": fell_back,
        "_method": method,
    }


def dense_margins(num, den, dt=None, wmin=1e-4, wmax=1e6, n=400001,
                  func=None):
    """Independent margins from a dense log grid + brentq refinement.
    func(w) (complex loop response at w rad/s) replaces num/den if given."""
    if dt is not None:
        wmax = min(wmax, math.pi / dt * (1 - 1e-9))

    if func is not None:
        L = func
    else:
        num = np.asarray(num, float)
        den = np.asarray(den, float)

        def L(w):
            if dt is None:
                return evalc(num, den, w)
            return evald(num, den, w, dt)

    # irrational offset so that "nice" crossing frequencies (e.g. exactly
    # 10 rad/s) never fall exactly on a grid point
    w = np.logspace(math.log10(wmin), math.log10(wmax), n) * (
        1.0 + 1e-6 * math.pi)
    if dt is not None:
        w = w[w < math.pi / dt]
    with np.errstate(all="ignore"):
        h = L(w)
        lm = np.log(np.abs(h))
    gc = []
    idx = np.nonzero(np.sign(lm[:-1]) * np.sign(lm[1:]) < 0)[0]
    for i in idx:
        f = lambda x: float(np.log(np.abs(L(x))))
        gc.append(opt.brentq(f, w[i], w[i + 1], xtol=1e-14, rtol=1e-15))
    pc = []
    im = h.imag
    idx = np.nonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]
    for i in idx:
        if not (h.real[i] < 0 or h.real[i + 1] < 0):
            continue
        f = lambda x: float(np.imag(L(x)))
        x = opt.brentq(f, w[i], w[i + 1], xtol=1e-14, rtol=1e-15)
        hx = L(x)
        if np.isfinite(hx) and hx.real < 0:
            pc.append(x)
    gm_db = [-20 * math.log10(abs(L(x))) for x in pc]
    pm = [float(np.remainder(np.degrees(np.angle(L(x))), 360.0) - 180.0)
          for x in gc]
    return {"phase_crossings": pc, "gain_crossings": gc,
            "gm_db": gm_db, "pm_deg": pm}


def compare_margins(label, m, d):
    """Print python-control vs dense-grid margins, return max rel. error."""
    pc_w = sorted(v for v in m["all_phase_crossings"] if v is not None
                  and v > 0)
    gc_w = sorted(v for v in m["all_gain_crossings"] if v is not None)
    print("  [%s] python-control: gm=%s dB @ %s, pm=%s deg @ %s"
          % (label, _f(m["gm_db"]), _f(m["wcg"]), _f(m["pm_deg"]),
             _f(m["wcp"])))
    print("  [%s] pc  phase crossings %s" % (label, _fl(pc_w)))
    print("  [%s] grid phase crossings %s gm_db %s"
          % (label, _fl(d["phase_crossings"]), _fl(d["gm_db"])))
    print("  [%s] pc  gain crossings %s" % (label, _fl(gc_w)))
    print("  [%s] grid gain crossings %s pm %s"
          % (label, _fl(d["gain_crossings"]), _fl(d["pm_deg"])))
    err = 0.0
    for a, b in ((pc_w, d["phase_crossings"]), (gc_w, d["gain_crossings"])):
        for x in a:
            if b:
                err = max(err, min(abs(x - y) / x for y in b))
            else:
                err = max(err, 1.0)
        for y in b:
            if a:
                err = max(err, min(abs(x - y) / y for x in a))
            else:
                err = max(err, 1.0)
    print("  [%s] max rel. crossing mismatch %.2e" % (label, err))
    return err


def select_like_pc(d):
    """Apply python-control's selection rule to dense-grid crossings:
    gm closest to 0 dB, smallest |pm|."""
    out = {"gm_db": None, "wcg": None, "pm_deg": None, "wcp": None}
    if d["gm_db"]:
        i = int(np.argmin(np.abs(d["gm_db"])))
        out["gm_db"], out["wcg"] = d["gm_db"][i], d["phase_crossings"][i]
    if d["pm_deg"]:
        i = int(np.argmin(np.abs(d["pm_deg"])))
        out["pm_deg"], out["wcp"] = d["pm_deg"][i], d["gain_crossings"][i]
    return out


def _f(x):
    return "None" if x is None else "%.10g" % x


def _fl(xs):
    return "[" + ", ".join("%.8g" % x for x in xs) + "]"


def public_margins(m):
    return {k: v for k, v in m.items() if not k.startswith("_")}


# ----------------------------------------------------------------------------
# 4. margins.json, bandwidth.json
# ----------------------------------------------------------------------------

def zpk_poly(zeros, poles, k):
    return k * np.real(np.poly(zeros)), np.real(np.poly(poles))


def gen_margins():
    cases = []
    cont = [
        ("type0_3rd_K20", [20.0], np.poly([-1.0, -2.0, -3.0])),
        ("type0_3rd_triple_pole_K4", [4.0], np.poly([-1.0, -1.0, -1.0])),
        ("type0_3rd_unstable_K100", [100.0], np.poly([-1.0, -2.0, -3.0])),
        ("type0_3rd_no_gain_crossing", [0.5], np.poly([-1.0, -1.0, -1.0])),
        ("type1_K10_s_s1_s5", [10.0], np.poly([0.0, -1.0, -5.0])),
        # integrator + lightly damped non-collocated resonance at 10 rad/s:
        # three gain crossings, closed loop unstable (gm < 0 dB)
        ("resonant_noncollocated", [2.0 * 100.0],
         pmul([1.0, 0.0], [1.0, 2 * 0.05 * 10.0, 100.0])),
        # collocated antiresonance/resonance pair: several gain crossings,
        # no phase crossing (gm infinite)
        ("resonant_collocated",
         list(np.polymul([1.0], [1.0, 2 * 0.02 * 5.0, 25.0]) * (2.0 * 4.0)),
         pmul([1.0, 0.0], [1.0, 2 * 0.02 * 10.0, 100.0])),
        ("time_constant_spread",
         [50.0], pmul([100.0, 1.0], [1.0, 1.0], [0.01, 1.0])),
        ("conditionally_stable",
         list(4.0 * pmul([1.0, 0.5], [1.0, 0.5])),
         pmul([1.0, 0.0, 0.0, 0.0], [1.0 / 20.0, 1.0], [1.0 / 20.0, 1.0])),
        ("pi_plus_lag", list(5.0 * np.array([1.0, 2.0])),
         pmul([1.0, 0.0], [1.0, 1.0], [0.05, 1.0])),
    ]
    max_err = 0.0
    for name, num, den in cont:
        num, den = normalise(num, den)
        sys_ = ct.tf(num, den)
        m = pc_margins(sys_, "best")
        print("margins:", name)
        d = dense_margins(num, den)
        max_err = max(max_err, compare_margins(name, m, d))
        cases.append({"name": name, "num": farr(num), "den": farr(den),
                      "dt": None, **public_margins(m)})

    # discrete loops: ZOH(plant) * z^-1 (computational delay)
    disc = [
        ("zoh_type1_dt0.1_delay", [1.0], [1.0, 1.0, 0.0], 0.1),
        ("zoh_type0_3rd_dt0.1_delay", [20.0], np.poly([-1.0, -2.0, -3.0]),
         0.1),
        ("zoh_servo_dt0.001_delay", [150.0 * TWO_PI * 50.0],
         [1.0, TWO_PI * 50.0, 0.0], 0.001),
        ("zoh_lowpass_dt0.001_delay", [20.0 * 100.0], [1.0, 100.0], 0.001),
    ]
    zinv = ct.tf([1.0], [1.0, 0.0], True)
    for name, num, den, dt in disc:
        num, den = normalise(num, den)
        pd = ct.sample_system(ct.tf(num, den), dt, method="zoh")
        nz, dz = tfnd(pd)
        L = ct.tf(nz, pmul(dz, [1.0, 0.0]), dt)
        nL, dL = normalise(*tfnd(L))
        L = ct.tf(nL, dL, dt)
        m_best = pc_margins(L, "best")
        m = pc_margins(L, "poly")
        print("margins:", name, "(method='best' falls back to frd)"
              if m_best["_fell_back_to_frd"] else "")
        d = dense_margins(nL, dL, dt=dt)
        max_err = max(max_err, compare_margins(name, m, d))
        extra = {"method": "poly"}
        if m_best["_fell_back_to_frd"]:
            compare_margins(name + " frd", m_best, d)
            extra["default_method_frd"] = {
                k: m_best[k] for k in ("gm_db", "pm_deg", "wcg", "wcp")}
        cases.append({"name": name, "num": farr(nL), "den": farr(dL),
                      "dt": dt, "continuous_plant_num": farr(num),
                      "continuous_plant_den": farr(den), **public_margins(m),
                      **extra})
    print("margins: max crossing mismatch vs dense grid: %.2e" % max_err)
    write_json(LTI_DIR, "margins.json", {
        "notes": "control.stability_margins(sys) for gm_db/pm_deg/wcg/wcp "
                 "(+ sm, wms), returnall=True for the all_* lists. "
                 "python-control picks, among all phase crossings, the gain "
                 "margin closest to 0 dB (min |log gm|), and among all gain "
                 "crossings the smallest |pm|. wcg = python-control wpc "
                 "(phase crossover), wcp = wgc (gain crossover). "
                 "pm = mod(angle deg, 360) - 180. gm/pm null if infinite "
                 "(no crossing), their frequency then null too. "
                 "all_phase_crossings only contains crossings of the "
                 "negative real axis (L(jw) real and <= 0). Discrete loops "
                 "are ZOH(continuous_plant) * z^-1; only 0 <= w < pi/dt. "
                 "For discrete loops the values are from "
                 "method='poly' (exact polynomial roots on the unit "
                 "circle, verified against a dense grid); where the default "
                 "method='best' falls back to the interpolated FRD method "
                 "(python-control heuristic: ||num(z)num(1/z)|| < 1e-4 "
                 "||den(z)den(1/z)||), its (less accurate) result is kept "
                 "in default_method_frd.",
        "cases": cases,
    })

    # bandwidth
    bcases = []
    bw_sys = []
    for name, num, den in cont:
        if name in ("type0_3rd_K20", "type1_K10_s_s1_s5",
                    "time_constant_spread", "pi_plus_lag",
                    "type0_3rd_triple_pole_K4"):
            num, den = normalise(num, den)
            cl = ct.feedback(ct.tf(num, den), 1)
            bw_sys.append(("feedback_" + name, cl))
    z = 0.2
    bw_sys.append(("second_order_zeta0.2",
                   ct.tf([1.0], [1.0, 2 * z, 1.0])))
    b, a = sig.butter(2, 1.0, analog=True)
    bw_sys.append(("butter2_wn1", ct.tf(b, a)))
    b, a = sig.butter(4, TWO_PI * 59.6, analog=True)
    bw_sys.append(("butter4_59.6hz", ct.tf(b, a)))
    b, a = sig.cheby1(3, 1.0, 1.0, analog=True)
    bw_sys.append(("cheby1_3_1db_wn1", ct.tf(b, a)))
    for name, s_ in bw_sys:
        n_, d_ = normalise(*tfnd(s_))
        s_ = ct.tf(n_, d_)
        bw = ct.bandwidth(s_)
        dc = ct.dcgain(s_)
        # check: |G(j bw)| = |dc| * 10^(-3/20)
        chk = abs(evalc(n_, d_, [bw])[0]) / abs(dc)
        assert abs(20 * math.log10(chk) + 3.0) < 1e-9, name
        print("bandwidth: %-32s %.12g rad/s  dc=%.12g" % (name, bw, dc))
        bcases.append({"name": name, "num": farr(n_), "den": farr(d_),
                       "bandwidth": fnum(bw), "dcgain": fnum(np.real(dc))})
    write_json(LTI_DIR, "bandwidth.json", {
        "notes": "control.bandwidth(sys) (dbdrop=-3): first frequency "
                 "(rad/s) where |G(jw)| < |dcgain| * 10^(-3/20).",
        "cases": bcases,
    })


# ----------------------------------------------------------------------------
# haptic plant (shared by c2d.json and design_pc.json)
# ----------------------------------------------------------------------------

PARAMS = dict(M_m=0.062, M_g=0.450, M_u=0.050, K_t=37.70e3, K_u=100.0,
              C_m=4.713, C_g=38.915, C_u=2.683)


def plant_polys(K_u, P=PARAMS):
    """Eq1 = X_m/F_m = Ng/D, Eq2 = F_u/X_m = K_t Pu/Ng, Eq1*Eq2 = K_t Pu/D."""
    M_m, M_g, M_u = P["M_m"], P["M_g"], P["M_u"]
    K_t, C_m, C_g, C_u = P["K_t"], P["C_m"], P["C_g"], P["C_u"]
    M_gu, C_gu, K_g = M_g + M_u, C_g + C_u, K_t + K_u
    Ng = np.array([M_gu, C_gu, K_g])
    # D = (M_m s^2 + C_m s + K_t) Ng - K_t^2, expanded analytically so that
    # the constant term K_t*K_u is exact (it is exactly 0 for K_u = 0)
    D = np.array([M_m * M_gu,
                  M_m * C_gu + C_m * M_gu,
                  M_m * K_g + C_m * C_gu + K_t * M_gu,
                  C_m * K_g + K_t * C_gu,
                  K_t * K_u])
    Dchk = np.polysub(np.polymul([M_m, C_m, K_t], Ng), [K_t * K_t])
    assert np.allclose(D, Dchk, rtol=1e-9, atol=1e-6 * K_t), (D, Dchk)
    Pu = np.array([M_u, C_u, K_u])
    return {"Ng": Ng, "D": D, "Pu": Pu,
            "eq1": (Ng, D), "eq2": (K_t * Pu, Ng), "eq12": (K_t * Pu, D)}


# ----------------------------------------------------------------------------
# 5. c2d.json
# ----------------------------------------------------------------------------

def c2d_entry(num, den, dt, method, prewarp=None):
    sysc = ct.tf(np.asarray(num, float), np.asarray(den, float))
    pc_method = {"tustin": "tustin", "tustin_prewarp": "tustin",
                 "bilinear": "bilinear", "zoh": "zoh"}[method]
    if prewarp is not None:
        sysd = ct.sample_system(sysc, dt, method=pc_method,
                                prewarp_frequency=prewarp)
    else:
        sysd = ct.sample_system(sysc, dt, method=pc_method)
    nd, dd = normalise(*tfnd(sysd))
    nd = pad_to(nd, len(dd))
    # cross-check tustin against a direct bilinear substitution
    if pc_method in ("tustin", "bilinear"):
        c = (2.0 / dt) if prewarp is None else prewarp / math.tan(
            prewarp * dt / 2.0)
        w = np.linspace(0.01, 0.99, 7) * math.pi / dt
        z = np.exp(1j * w * dt)
        s = c * (z - 1) / (z + 1)
        hc = np.polyval(num, s) / np.polyval(den, s)
        hd = np.polyval(nd, z) / np.polyval(dd, z)
        assert np.allclose(hc, hd, rtol=1e-8), (num, den, method)
    n0, d0 = normalise(num, den)
    degenerate = prewarp is not None and abs(prewarp * dt / 2.0
                                             - math.pi / 2.0) < 1e-9
    return {"num": farr(n0), "den": farr(d0), "dt": dt,
            "degenerate_prewarp_at_nyquist": degenerate,
            "method": "tustin" if method == "bilinear" else method,
            "pc_method": pc_method,
            "prewarp_rad_s": fnum(prewarp),
            "numd": farr(nd), "dend": farr(dd)}


def gen_c2d():
    w500 = TWO_PI * 500.0
    w596 = TWO_PI * 59.6
    w712 = TWO_PI * 7.12
    b_c1, a_c1 = sig.cheby1(3, 1.0, w596, analog=True)
    b_b2, a_b2 = sig.butter(2, w712, analog=True)
    pl = plant_polys(PARAMS["K_u"])
    cases = [
        c2d_entry([w500], [1.0, w500], 0.001, "tustin_prewarp", w500),
        c2d_entry([w500], [1.0, w500], 0.001, "zoh"),
        c2d_entry([w500], [1.0, w500], 0.001, "tustin"),
        c2d_entry([w500], [1.0, w500], 0.0001, "tustin_prewarp", w500),
        c2d_entry(b_c1, a_c1, 0.001, "tustin_prewarp", w596),
        c2d_entry(b_c1, a_c1, 0.001, "tustin"),
        c2d_entry(b_b2, a_b2, 0.001, "tustin_prewarp", w712),
        c2d_entry(pl["eq1"][0], pl["eq1"][1], 0.001, "zoh"),
        c2d_entry(pl["eq12"][0], pl["eq12"][1], 0.001, "zoh"),
        c2d_entry([1.0], [1.0, 2.0, 0.0], 0.1, "zoh"),
        c2d_entry([1.0, 1.0], [1.0, 10.0], 0.01, "tustin"),
        c2d_entry([1.0, 1.0], [1.0, 10.0], 0.01, "bilinear"),
        c2d_entry([1.0], [1.0, 0.6, 1.0], 0.1, "zoh"),
        c2d_entry([1.0], [1.0, 0.6, 1.0], 0.1, "tustin"),
    ]
    print("c2d: %d cases" % len(cases))
    write_json(LTI_DIR, "c2d.json", {
        "notes": "control.sample_system(sys, dt, method, prewarp_frequency). "
                 "method 'tustin' = python-control 'tustin'/'bilinear' "
                 "(pc_method records which string was passed; identical "
                 "results). 'tustin_prewarp' = method='tustin' with "
                 "prewarp_frequency=prewarp_rad_s (python-control samples "
                 "with Twarp = 2 tan(w dt/2)/w, i.e. s = w/tan(w dt/2) "
                 "(z-1)/(z+1)). numd/dend normalised to dend[0]==1, numd "
                 "left-padded with zeros to len(dend). num/den = continuous "
                 "system normalised to den[0]==1. "
                 "degenerate_prewarp_at_nyquist: prewarp frequency == pi/dt "
                 "(e.g. 2 pi 500 at dt = 1 ms): Twarp = 2 tan(pi/2)/w with "
                 "tan(fl(pi/2)) = 1.633e16, so the result is (z+1)/(z+1) up "
                 "to rounding (numd[1] = 1.0000000000000002 is noise); "
                 "compare with an absolute tolerance.",
        "cases": cases,
    })
    return cases


# ----------------------------------------------------------------------------
# 6. step.json, lfilter.json
# ----------------------------------------------------------------------------

def gen_step_lfilter():
    cases = []
    cheb_b, cheb_a = sig.cheby1(3, 1.0, 1.0, analog=True)
    cont = [
        ("second_order_zeta0.3", [1.0], [1.0, 0.6, 1.0], 30.0),
        ("third_order", [6.0], np.poly([-1.0, -2.0, -3.0]), 10.0),
        ("cheby1_3_1db_wn1", cheb_b, cheb_a, 40.0),
        ("nmp_zero", [-2.0, 2.0], [1.0, 2.0, 2.0], 10.0),
        ("lhp_zero_overshoot", [5.0, 1.0], [1.0, 1.4, 1.0], 15.0),
    ]
    for name, num, den, T in cont:
        num, den = normalise(num, den)
        t = np.linspace(0.0, T, 201)
        r = ct.step_response(ct.tf(num, den), T=t)
        y = np.asarray(r.outputs, float).ravel()
        # cross-check with scipy
        _, ys = sig.step(sig.lti(num, den), T=t)
        err = np.max(np.abs(y - ys))
        print("step: %-24s max|control - scipy| = %.2e" % (name, err))
        assert err < 1e-6
        cases.append({"name": name, "num": farr(num), "den": farr(den),
                      "dt": None, "t": farr(t), "y": farr(y)})

    w596 = TWO_PI * 59.6
    b, a = sig.cheby1(3, 1.0, w596, analog=True)
    cheb_d = ct.sample_system(ct.tf(b, a), 0.001, method="tustin",
                              prewarp_frequency=w596)
    b2, a2 = sig.butter(2, TWO_PI * 7.12, analog=True)
    butt_d = ct.sample_system(ct.tf(b2, a2), 0.001, method="tustin",
                              prewarp_frequency=TWO_PI * 7.12)
    zoh_d = ct.sample_system(ct.tf([4.0], [1.0, 1.2, 4.0]), 0.1,
                             method="zoh")
    disc = [("cheby1_3_1db_59.6hz_tustin_prewarp_dt0.001", cheb_d, 300),
            ("zoh_second_order_dt0.1", zoh_d, 100)]
    for name, sd, n in disc:
        nd, dd = normalise(*tfnd(sd))
        nd = pad_to(nd, len(dd))
        dt = float(sd.dt)
        t = np.arange(n) * dt
        r = ct.step_response(ct.tf(nd, dd, dt), T=t)
        y = np.asarray(r.outputs, float).ravel()
        ys = sig.lfilter(nd, dd, np.ones(n))
        err = np.max(np.abs(y - ys))
        print("step: %-24s max|control - lfilter| = %.2e" % (name, err))
        assert err < 1e-9
        cases.append({"name": name, "num": farr(nd), "den": farr(dd),
                      "dt": dt, "t": farr(t), "y": farr(y)})
    write_json(LTI_DIR, "step.json", {
        "notes": "control.step_response(sys, T=t).outputs; continuous: "
                 "t = linspace(0, T, 201); discrete: t = arange(n)*dt, "
                 "num/den in z (den[0]==1, num padded).",
        "cases": cases,
    })

    # lfilter
    rng = np.random.default_rng(12345)
    x = 0.1 * rng.standard_normal(2000)
    x[100:] += 1.0
    be, ae = sig.ellip(6, 0.5, 50.0, 0.2)
    filt = [
        ("cheby1_3_1db_59.6hz_tustin_prewarp_dt0.001",
         *normalise(*tfnd(cheb_d))),
        ("butter2_7.12hz_tustin_prewarp_dt0.001",
         *normalise(*tfnd(butt_d))),
        ("ellip6_0.5db_50db_0.2_digital", *normalise(be, ae)),
    ]
    lcases = []
    for name, bb, aa in filt:
        bb = pad_to(bb, len(aa))
        y = sig.lfilter(bb, aa, x)
        sos = sig.tf2sos(bb, aa)
        ysos = sig.sosfilt(sos, x)
        print("lfilter: %-44s max|lfilter - sosfilt| = %.2e"
              % (name, np.max(np.abs(y - ysos))))
        lcases.append({"name": name, "b": farr(bb), "a": farr(aa),
                       "sos": [farr(row) for row in sos],
                       "x": farr(x), "y": farr(y)})
    write_json(LTI_DIR, "lfilter.json", {
        "notes": "scipy.signal.lfilter(b, a, x) with zero initial state; "
                 "x = 0.1*N(0,1) noise (numpy default_rng(12345)) + unit "
                 "step from sample 100 on; sos = scipy.signal.tf2sos(b, a) "
                 "rows [b0 b1 b2 a0 a1 a2]. ellip = scipy.signal.ellip(6, "
                 "0.5, 50, 0.2) (digital, normalised frequency).",
        "cases": lcases,
    })


# ----------------------------------------------------------------------------
# 7. design_pc.json
# ----------------------------------------------------------------------------

def gen_design():
    P = PARAMS
    M_m, M_g, M_u = P["M_m"], P["M_g"], P["M_u"]
    K_t, K_u = P["K_t"], P["K_u"]
    M_tot = M_m + M_g + M_u
    M_gu = M_g + M_u
    M_r = M_m * M_gu / M_tot
    s_u = math.sqrt(K_u / M_tot) / TWO_PI
    s_r = math.sqrt(K_t / M_r) / TWO_PI
    s_g = math.sqrt(K_t / M_gu) / TWO_PI
    s_up = math.sqrt(K_u / M_u) / TWO_PI
    print("design: M_tot=%.6g s_u=%.6g Hz s_r=%.6g Hz s_g=%.6g Hz "
          "s_u'=%.6g Hz" % (M_tot, s_u, s_r, s_g, s_up))

    pl = plant_polys(K_u)
    Ng, D, Pu = pl["Ng"], pl["D"], pl["Pu"]

    # filters
    w1 = TWO_PI * 59.6
    w2 = TWO_PI * 500.0
    wf = TWO_PI * s_up
    b1, a1 = sig.cheby1(3, 1.0, w1, analog=True)
    b1 = strip_leading_zeros(b1)
    z1, p1, k1 = sig.cheby1(3, 1.0, w1, analog=True, output="zpk")
    bf, af = sig.butter(2, wf, analog=True)
    bf = strip_leading_zeros(bf)

    # s_p: lowest frequency where phase(F_V1) = -60 deg (continuous phase)
    def fv1_phase_deg(f):
        return math.degrees(float(factor_phase(z1, p1, k1,
                                               np.array([TWO_PI * f]))[0]))
    fgrid = np.logspace(-2, math.log10(59.6), 2000)
    ph = np.array([fv1_phase_deg(f) for f in fgrid])
    i = int(np.nonzero(ph <= -60.0)[0][0])
    s_p = opt.brentq(lambda f: fv1_phase_deg(f) + 60.0, fgrid[i - 1],
                     fgrid[i], xtol=1e-14, rtol=1e-15)
    chk = math.degrees(np.unwrap(np.angle(
        evalc(b1, a1, [TWO_PI * s_p / 10, TWO_PI * s_p])))[-1])
    assert abs(chk + 60.0) < 1e-8, chk
    K_v = M_tot * TWO_PI * s_p
    K_f = 0.52
    print("design: s_p=%.12g Hz K_v=%.12g" % (s_p, K_v))

    s_ = np.array([1.0, 0.0])
    sw2 = np.array([1.0, w2])

    def velocity_polys(pl_, K_v_):
        """L_v = K_v F_V1 F_V2 s Eq1; T_v = K_v F_V1 s Eq1/(1+L_v);
        Delta_v = a1 (s+w2) D + K_v b1 w2 s Ng (common denominator)."""
        Ng_, D_ = pl_["Ng"], pl_["D"]
        if D_[-1] == 0.0:     # K_u = 0: cancel the s of s*Eq1 exactly
            sNg, Dred = Ng_, D_[:-1]
        else:
            sNg, Dred = np.polymul(s_, Ng_), D_
        Lv_num = K_v_ * w2 * np.polymul(b1, sNg)
        Lv_den = pmul(a1, sw2, Dred)
        Delta = np.polyadd(Lv_den, Lv_num)
        Tv_num = K_v_ * pmul(b1, sNg, sw2)
        return Lv_num, Lv_den, Tv_num, Delta

    def force_polys(pl_, K_v_, K_f_):
        """L_f = F_f K_f K_v F_V1 Eq1 Eq2/(1+L_v)
             = bf K_f K_v b1 K_t Pu (s+w2) / (af Delta_v)
        (a1 and D cancel exactly, algebraically; no minreal used)."""
        _, _, _, Delta = velocity_polys(pl_, K_v_)
        if pl_["D"][-1] == 0.0:
            raise ValueError("force loop needs K_u > 0")
        Lf_num = K_f_ * K_v_ * K_t * pmul(bf, b1, pl_["Pu"], sw2)
        Lf_den = pmul(af, Delta)
        return Lf_num, Lf_den

    # --- velocity loop (K_u = 100)
    Lv_num, Lv_den, Tv_num, Delta_v = velocity_polys(pl, K_v)
    Lv_num, Lv_den = normalise(Lv_num, Lv_den)
    Lv = ct.tf(Lv_num, Lv_den)
    # cross-check against the naive python-control product
    Fv1 = ct.tf(b1, a1)
    Fv2 = ct.tf([w2], [1.0, w2])
    Eq1 = ct.tf(Ng, D)
    Lv_naive = K_v * Fv1 * Fv2 * ct.tf([1.0, 0.0], [1.0]) * Eq1
    wchk = np.logspace(-1, 5, 50)
    assert np.allclose(Lv(1j * wchk), Lv_naive(1j * wchk), rtol=1e-9)
    mv = pc_margins(Lv)
    print("design: velocity loop")
    compare_margins("L_v", mv, dense_margins(Lv_num, Lv_den, wmin=1e-3,
                                             wmax=1e6))
    s_r_w = TWO_PI * s_r
    att_filters = 20 * math.log10(abs(evalc(b1, a1, [s_r_w])[0]
                                      * evalc([w2], sw2, [s_r_w])[0]))
    att_fv1 = 20 * math.log10(abs(evalc(b1, a1, [s_r_w])[0]))
    loop_at_sr = 20 * math.log10(abs(evalc(Lv_num, Lv_den, [s_r_w])[0]))

    # velocity bandwidth with K_u = 0 (finger mass and damping kept)
    pl0 = plant_polys(0.0)
    Lv0_num, Lv0_den, Tv0_num, Delta0 = velocity_polys(pl0, K_v)
    Tv0_num, Tv0_den = normalise(Tv0_num, Delta0)
    Tv0 = ct.tf(Tv0_num, Tv0_den)
    bw_free = float(ct.bandwidth(Tv0)) / TWO_PI
    # cross-check against the naive product with K_u = 0
    sj = 1j * wchk
    seq1_0 = sj * np.polyval(pl0["Ng"], sj) / np.polyval(pl0["D"], sj)
    tv0_fac = K_v * Fv1(sj) * seq1_0 / (1 + K_v * Fv1(sj) * Fv2(sj) * seq1_0)
    assert np.allclose(Tv0(sj), tv0_fac, rtol=1e-9)
    print("design: velocity free bandwidth = %.12g Hz (dc %.6g)"
          % (bw_free, ct.dcgain(Tv0)))
    Tv_num_n, Tv_den_n = normalise(Tv_num, Delta_v)

    # --- force loop
    Lf_num, Lf_den = normalise(*force_polys(pl, K_v, K_f))
    Lf = ct.tf(Lf_num, Lf_den)
    Ff = ct.tf(bf, af)
    Eq2 = ct.tf(pl["eq2"][0], pl["eq2"][1])
    Lf_naive = Ff * K_f * K_v * Fv1 * Eq1 * Eq2 / (1 + Lv_naive)
    print("design: naive python-control L_f order %d, polynomial L_f order %d"
          % (len(tfnd(Lf_naive)[1]) - 1, len(Lf_den) - 1))
    lv_fac = K_v * Fv1(sj) * Fv2(sj) * sj * Eq1(sj)
    lf_fac = Ff(sj) * K_f * K_v * Fv1(sj) * Eq1(sj) * Eq2(sj) / (1 + lv_fac)
    e_lf = np.max(np.abs(Lf(sj) / lf_fac - 1))
    e_naive = np.max(np.abs(Lf_naive(sj) / lf_fac - 1))
    print("design: L_f polys vs factor evaluation rel err %.2e (naive "
          "product %.2e)" % (e_lf, e_naive))
    assert e_lf < 1e-9
    mf = pc_margins(Lf)
    print("design: force loop")
    compare_margins("L_f", mf, dense_margins(Lf_num, Lf_den, wmin=1e-3,
                                             wmax=1e6))
    Tf_num, Tf_den = normalise(Lf_num, np.polyadd(Lf_den, Lf_num))
    Tf = ct.tf(Tf_num, Tf_den)
    bw_f = float(ct.bandwidth(Tf)) / TWO_PI
    dc_f = float(np.real(ct.dcgain(Tf)))
    Lf0 = float(np.real(ct.dcgain(Lf)))
    static_err = 100.0 / (1.0 + Lf0)
    print("design: force bw=%.10g Hz dc=%.10g L_f(0)=%.10g (K_f K_v=%.10g) "
          "static err=%.6g %%" % (bw_f, dc_f, Lf0, K_f * K_v, static_err))
    # closed-loop poles must be stable for the numbers to mean anything
    print("design: max Re(closed-loop poles) velocity %.4g, force %.4g"
          % (np.max(np.roots(Delta_v).real),
             np.max(np.roots(Tf_den).real)))

    # --- discrete, T = 1 ms
    T = 0.001
    Pxd = ct.sample_system(ct.tf(*pl["eq1"]), T, method="zoh")
    Pfd = ct.sample_system(ct.tf(*pl["eq12"]), T, method="zoh")
    nx, dx = normalise(*tfnd(Pxd))
    nf, df = normalise(*tfnd(Pfd))
    print("design: ZOH denominators identical: %s (max diff %.3e)"
          % (np.array_equal(dx, df), np.max(np.abs(dx - df))))
    assert np.allclose(dx, df, rtol=1e-12, atol=1e-14)
    Fv1d = ct.sample_system(Fv1, T, method="tustin", prewarp_frequency=w1)
    Fv2d = ct.sample_system(Fv2, T, method="tustin", prewarp_frequency=w2)
    Ffd = ct.sample_system(Ff, T, method="tustin", prewarp_frequency=wf)
    b1d, a1d = normalise(*tfnd(Fv1d))
    b2d_pc, a2d_pc = normalise(*tfnd(Fv2d))
    bfd, afd = normalise(*tfnd(Ffd))
    # F_V2 has its cut-off at 500 Hz = the Nyquist frequency of T = 1 ms:
    # prewarping there uses tan(pi/2) ~ 1.6e16, so python-control returns
    # (z+1)/(z+1) (up to rounding), i.e. F_V2d == 1 with a cancelling
    # pole/zero pair ON the unit circle at z = -1.  We cancel it exactly
    # (F_V2d := 1) for the spec'd design and also report a variant with
    # plain (un-prewarped) Tustin for F_V2.
    f_v2d_degenerate = bool(np.allclose(b2d_pc, a2d_pc, rtol=0,
                                        atol=1e-12))
    print("design: F_V2d (prewarp at 500 Hz = Nyquist) = %s / %s -> "
          "degenerate: %s" % (b2d_pc, a2d_pc, f_v2d_degenerate))
    Fv2d_plain = ct.sample_system(Fv2, T, method="tustin")
    b2d_plain, a2d_plain = normalise(*tfnd(Fv2d_plain))

    Dd_num, Dd_den = np.array([1.0, -1.0]), np.array([T, 0.0])
    z_ = np.array([1.0, 0.0])

    def hz(x):
        return None if x is None else x / TWO_PI

    def discrete_loops(b2d, a2d, label):
        # L_vd = z^-1 K_v F_V1d F_V2d D(z) P_xd
        Lvd_num = K_v * pmul(b1d, b2d, Dd_num, nx)
        Lvd_den = pmul(z_, a1d, a2d, Dd_den, dx)
        Delta_vd = np.polyadd(Lvd_den, Lvd_num)
        # L_fd = F_fd K_f z^-1 K_v F_V1d P_fd/(1+L_vd)
        #      = bfd K_f K_v b1d nf a2d (T z) / (afd Delta_vd)
        # (z^-1, a1d and the common ZOH denominator dx == df cancel exactly)
        Lfd_num = K_f * K_v * pmul(bfd, b1d, nf, a2d, Dd_den)
        Lfd_den = pmul(afd, Delta_vd)
        Lvd_num, Lvd_den = normalise(Lvd_num, Lvd_den)
        Lfd_num, Lfd_den = normalise(Lfd_num, Lfd_den)
        Lvd = ct.tf(Lvd_num, Lvd_den, T)
        Lfd = ct.tf(Lfd_num, Lfd_den, T)
        # check against a factor-by-factor complex evaluation on the unit
        # circle (no polynomial products)
        wd = np.linspace(0.001, 0.999, 60) * math.pi / T
        zz = np.exp(1j * wd * T)
        f_v2d = np.polyval(b2d, zz) / np.polyval(a2d, zz)
        lvd_fac = (K_v * Fv1d(zz) * f_v2d * (zz - 1) / (T * zz) * Pxd(zz)
                   / zz)
        lfd_fac = Ffd(zz) * K_f * K_v * Fv1d(zz) * Pfd(zz) / zz / (
            1 + lvd_fac)
        r1 = np.abs(Lvd(zz) / lvd_fac - 1)
        r2 = np.abs(Lfd(zz) / lfd_fac - 1)
        mid = (wd > 30.0) & (wd < 0.9 * math.pi / T)
        print("design[%s]: discrete loop polys vs factor evaluation: max "
              "rel err L_vd %.2e, L_fd %.2e (30 rad/s..0.9 Nyquist: %.2e, "
              "%.2e; the end points suffer from root clusters at z=1 and "
              "z=-1 where |L| is tiny)"
              % (label, r1.max(), r2.max(), r1[mid].max(), r2[mid].max()))
        assert r1[mid].max() < 1e-6 and r2[mid].max() < 1e-6

        def lvd_f(w):
            zz = np.exp(1j * np.asarray(w, float) * T)
            f_v2d = np.polyval(b2d, zz) / np.polyval(a2d, zz)
            return (K_v * Fv1d(zz) * f_v2d * (zz - 1) / (T * zz) * Pxd(zz)
                    / zz)

        def lfd_f(w):
            zz = np.exp(1j * np.asarray(w, float) * T)
            return Ffd(zz) * K_f * K_v * Fv1d(zz) * Pfd(zz) / zz / (
                1 + lvd_f(w))
        funcs = {"velocity_loop": lvd_f, "force_loop": lfd_f}
        res = {}
        for nm, L, n_, d_ in (("velocity_loop", Lvd, Lvd_num, Lvd_den),
                              ("force_loop", Lfd, Lfd_num, Lfd_den)):
            m = pc_margins(L, "best")
            mp = pc_margins(L, "poly")
            print("design[%s]: discrete %s%s" % (
                label, nm, " (method='best' falls back to frd)"
                if m["_fell_back_to_frd"] else ""))
            dd = dense_margins(None, None, dt=T, wmin=1e-2, func=funcs[nm])
            compare_margins(label + " " + nm + " best", m, dd)
            compare_margins(label + " " + nm + " poly", mp, dd)
            sel = select_like_pc(dd)
            res[nm] = {
                "gm_db": m["gm_db"], "pm_deg": m["pm_deg"],
                "crossover_hz": hz(m["wcp"]),
                "phase_crossover_hz": hz(m["wcg"]),
                "pc_method": "frd (fallback of method='best')"
                if m["_fell_back_to_frd"] else "poly (method='best')",
                "all_gain_crossings_hz": [hz(x) for x in
                                          m["all_gain_crossings"]],
                "all_pm_deg": m["all_pm_deg"],
                "all_phase_crossings_hz": [hz(x) for x in
                                           m["all_phase_crossings"]],
                "all_gm_db": m["all_gm_db"],
                "refined": {
                    "gm_db": sel["gm_db"], "pm_deg": sel["pm_deg"],
                    "crossover_hz": hz(sel["wcp"]),
                    "phase_crossover_hz": hz(sel["wcg"]),
                    "all_gain_crossings_hz": [hz(x) for x in
                                              dd["gain_crossings"]],
                    "all_pm_deg": dd["pm_deg"],
                    "all_phase_crossings_hz": [hz(x) for x in
                                               dd["phase_crossings"]],
                    "all_gm_db": dd["gm_db"],
                },
                "poly_method_unreliable": {
                    "gm_db": mp["gm_db"], "pm_deg": mp["pm_deg"],
                    "crossover_hz": hz(mp["wcp"]),
                    "phase_crossover_hz": hz(mp["wcg"]),
                    "all_gain_crossings_hz": [hz(x) for x in
                                              mp["all_gain_crossings"]],
                    "all_phase_crossings_hz": [hz(x) for x in
                                               mp["all_phase_crossings"]]},
            }
        res["velocity_loop"]["l_vd_num"] = farr(Lvd_num)
        res["velocity_loop"]["l_vd_den"] = farr(Lvd_den)
        res["force_loop"]["l_fd_num"] = farr(Lfd_num)
        res["force_loop"]["l_fd_den"] = farr(Lfd_den)
        rv = np.max(np.abs(np.roots(Delta_vd)))
        rf = np.max(np.abs(np.roots(np.polyadd(Lfd_den, Lfd_num))))
        print("design[%s]: max |closed-loop pole| velocity %.9f force %.9f"
              % (label, rv, rf))
        res["velocity_loop"]["max_abs_closed_loop_pole"] = float(rv)
        res["force_loop"]["max_abs_closed_loop_pole"] = float(rf)
        return res

    if f_v2d_degenerate:
        b2d, a2d = np.array([1.0]), np.array([1.0])
    else:
        b2d, a2d = b2d_pc, a2d_pc
    disc_main = discrete_loops(b2d, a2d, "spec")
    disc_var = discrete_loops(b2d_plain, a2d_plain, "F_V2 plain tustin")

    # --- robustness sweep over K_u (filters and gains of the K_u=100 design)
    rob = []
    for ku in (10.0, 25.0, 50.0, 75.0, 100.0, 150.0, 200.0):
        plk = plant_polys(ku)
        n_, d_ = normalise(*force_polys(plk, K_v, K_f))
        m = pc_margins(ct.tf(n_, d_))
        d = dense_margins(n_, d_, wmin=1e-3, wmax=1e6)
        compare_margins("K_u=%g" % ku, m, d)
        tn, td = normalise(n_, np.polyadd(d_, n_))
        bw = float(ct.bandwidth(ct.tf(tn, td))) / TWO_PI
        print("design: K_u=%6g gm=%s dB pm=%s deg bw=%.6g Hz"
              % (ku, _f(m["gm_db"]), _f(m["pm_deg"]), bw))
        rob.append({"k_u": ku, "gm_db": m["gm_db"], "pm_deg": m["pm_deg"],
                    "crossover_hz": hz(m["wcp"]),
                    "phase_crossover_hz": hz(m["wcg"]),
                    "bandwidth_hz": bw})

    out = {
        "notes": "Independent python-control/scipy computation. Loops are "
                 "built as explicit polynomials: L_f = bf K_f K_v b1 K_t Pu "
                 "(s+w2) / (af Delta_v), Delta_v = a1 (s+w2) D + K_v b1 w2 s "
                 "Ng, i.e. the exact algebraic cancellation of a1 and D "
                 "(no control.minreal on any fixture value). Margins from "
                 "control.stability_margins (gm closest to 0 dB among phase "
                 "crossings, smallest |pm| among gain crossings), checked "
                 "against a dense frequency grid. *_hz = rad/s / 2 pi. "
                 "attenuation_at_s_r_db = 20 log10 |F_V1 F_V2| at s_r; "
                 "fv1_attenuation_at_s_r_db = |F_V1| only; "
                 "loop_gain_at_s_r_db = |L_v|. bandwidth_free_hz: "
                 "control.bandwidth of T_v with K_u = 0 (the s of s*Eq1 "
                 "cancelled exactly against D(0) = 0). Discrete: T = 1 ms, "
                 "ZOH plants, Tustin filters prewarped at their own "
                 "cut-off, D(z) = (z-1)/(T z), one sample delay z^-1; "
                 "margins on the unit circle for 0 <= w < pi/T. F_V2's "
                 "cut-off 500 Hz IS the Nyquist frequency, so its prewarped "
                 "Tustin map is degenerate (tan(pi/2)): python-control "
                 "returns (z+1)/(z+1); it is cancelled exactly, i.e. "
                 "F_V2d = 1 in the main discrete results; "
                 "variant_f_v2d_tustin_no_prewarp uses plain Tustin for "
                 "F_V2 instead. Discrete margins: main values = "
                 "control.stability_margins default (method='best', which "
                 "falls back to its interpolated FRD method for these "
                 "loops; accurate to ~1e-7 relative); 'refined' = dense "
                 "grid + brentq on a factor-by-factor evaluation (most "
                 "accurate); 'poly_method_unreliable' = method='poly', "
                 "which for these order-9/12 z-polynomials accepts roots off "
                 "the unit circle (tolerance eps^(1/N) ~ 0.2) and reports "
                 "spurious crossings - do not test against it.",
        "params": {k: v for k, v in P.items()},
        "plant": {
            "s_u_hz": s_u, "s_g_hz": s_g, "s_r_hz": s_r,
            "s_u_prime_hz": s_up, "m_tot_kg": M_tot, "m_r_kg": M_r,
            "eq1_num": farr(pl["eq1"][0]), "eq1_den": farr(pl["eq1"][1]),
            "eq2_num": farr(pl["eq2"][0]), "eq2_den": farr(pl["eq2"][1]),
            "eq12_num": farr(pl["eq12"][0]), "eq12_den": farr(pl["eq12"][1]),
        },
        "filters": {
            "f_v1_num": farr(b1), "f_v1_den": farr(a1),
            "f_v2_num": [w2], "f_v2_den": [1.0, w2],
            "f_f_num": farr(bf), "f_f_den": farr(af),
            "f_f_cutoff_hz": s_up,
        },
        "velocity_loop": {
            "s_p_hz": s_p, "k_v": K_v,
            "gm_db": mv["gm_db"], "pm_deg": mv["pm_deg"],
            "crossover_hz": hz(mv["wcp"]),
            "phase_crossover_hz": hz(mv["wcg"]),
            "all_gain_crossings_hz": [hz(x) for x in
                                      mv["all_gain_crossings"]],
            "all_pm_deg": mv["all_pm_deg"],
            "all_phase_crossings_hz": [hz(x) for x in
                                       mv["all_phase_crossings"]],
            "all_gm_db": mv["all_gm_db"],
            "bandwidth_free_hz": bw_free,
            "attenuation_at_s_r_db": att_filters,
            "fv1_attenuation_at_s_r_db": att_fv1,
            "loop_gain_at_s_r_db": loop_at_sr,
            "l_v_num": farr(Lv_num), "l_v_den": farr(Lv_den),
            "t_v_num": farr(Tv_num_n), "t_v_den": farr(Tv_den_n),
            "t_v_free_num": farr(Tv0_num), "t_v_free_den": farr(Tv0_den),
        },
        "force_loop": {
            "k_f": K_f,
            "gm_db": mf["gm_db"], "pm_deg": mf["pm_deg"],
            "crossover_hz": hz(mf["wcp"]),
            "phase_crossover_hz": hz(mf["wcg"]),
            "all_gain_crossings_hz": [hz(x) for x in
                                      mf["all_gain_crossings"]],
            "all_pm_deg": mf["all_pm_deg"],
            "all_phase_crossings_hz": [hz(x) for x in
                                       mf["all_phase_crossings"]],
            "all_gm_db": mf["all_gm_db"],
            "bandwidth_hz": bw_f, "dc_gain": dc_f,
            "static_error_pct": static_err,
            "l_f_num": farr(Lf_num), "l_f_den": farr(Lf_den),
            "t_f_num": farr(Tf_num), "t_f_den": farr(Tf_den),
        },
        "discrete": {
            "t_s": T,
            "velocity_loop": disc_main["velocity_loop"],
            "force_loop": disc_main["force_loop"],
            "f_v2d_prewarp_at_nyquist_degenerate": f_v2d_degenerate,
            "f_v2d_pc_num": farr(pad_to(b2d_pc, len(a2d_pc))),
            "f_v2d_pc_den": farr(a2d_pc),
            "f_v2d_used_num": farr(b2d), "f_v2d_used_den": farr(a2d),
            "variant_f_v2d_tustin_no_prewarp": {
                "f_v2d_num": farr(pad_to(b2d_plain, len(a2d_plain))),
                "f_v2d_den": farr(a2d_plain),
                "velocity_loop": disc_var["velocity_loop"],
                "force_loop": disc_var["force_loop"],
            },
            "p_xd_num": farr(pad_to(nx, len(dx))), "p_xd_den": farr(dx),
            "p_fd_num": farr(pad_to(nf, len(df))), "p_fd_den": farr(df),
            "f_v1d_num": farr(pad_to(b1d, len(a1d))), "f_v1d_den": farr(a1d),
            "f_fd_num": farr(pad_to(bfd, len(afd))), "f_fd_den": farr(afd),
        },
        "robustness": rob,
    }
    write_json(CTRL_DIR, "design_pc.json", out)
    return out


def main():
    np.set_printoptions(precision=6, linewidth=120)
    gen_filters()
    gen_tf_ops()
    gen_roots()
    gen_margins()
    gen_c2d()
    gen_step_lfilter()
    gen_design()
    total = 0
    for d in (LTI_DIR, CTRL_DIR):
        for f in sorted(os.listdir(d)):
            if f.endswith(".json"):
                total += os.path.getsize(os.path.join(d, f))
    print("total fixture size: %d bytes" % total)


if __name__ == "__main__":
    sys.exit(main())
