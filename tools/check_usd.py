#!/usr/bin/env python3
"""Check a comb USD export (a single BasisCurves groom).

Usage:
    .venv/bin/python tools/check_usd.py FILE.usda [--expect-curves N]
                                        [--expect-points-json FILE.json]

1. Opens the stage with pxr.Usd.Stage.Open.
2. Runs every registered pxr.UsdValidation validator on the stage; any issue
   of severity Error fails the check, warnings/infos are printed (stderr).
3. Finds the single UsdGeom.BasisCurves prim and checks:
   type cubic, basis catmullRom, wrap pinned, sum(curveVertexCounts) ==
   len(points), len(widths) == len(points) with vertex interpolation,
   primvars:displayColor and primvars:st with one value per curve (uniform),
   stage upAxis == "Y" and metersPerUnit authored.
4. Optional: the curve count, and the points against a JSON [[x,y,z], ...]
   list within 1e-6 absolute.

On success prints one JSON line to stdout and exits 0:
    {"ok": true, "curves": N, "points": M, "validation_errors": 0,
     "validation_warnings": K}
On failure prints the reasons to stderr and exits 1.
"""

import argparse
import json
import math
import os
import sys

try:
    import numpy as np
except ImportError:  # installed with OpenImageIO by tools/setup.sh
    sys.exit("check_usd: FAIL: numpy is required (run tools/setup.sh and "
             "use .venv/bin/python)")

POINT_TOL = 1e-6


def eprint(*args):
    print(*args, file=sys.stderr)


def fail(reasons):
    if isinstance(reasons, str):
        reasons = [reasons]
    for r in reasons:
        eprint(f"check_usd: FAIL: {r}")
    sys.exit(1)


def fmt(v):
    """(x, y, z) with up to 9 significant digits."""
    return "(" + ", ".join(f"{float(c):.9g}" for c in v) + ")"


def import_pxr():
    try:
        from pxr import Usd, UsdGeom, UsdValidation  # noqa: F401
    except ImportError as exc:
        fail(f"cannot import pxr (usd-core); run tools/setup.sh and use "
             f".venv/bin/python ({exc})")
    return Usd, UsdGeom, UsdValidation


def run_validators(stage, UsdValidation):
    """Run all registered validators. Returns (errors, warnings, infos) as
    lists of strings."""
    registry = UsdValidation.ValidationRegistry()
    validators = registry.GetOrLoadAllValidators()
    context = UsdValidation.ValidationContext(validators)
    issues = context.Validate(stage)
    errors, warnings, infos = [], [], []
    T = UsdValidation.ValidationErrorType
    for issue in issues:
        if issue.HasNoError():
            continue
        kind = issue.GetType()
        sites = []
        for site in issue.GetSites():
            try:
                if site.IsPrim() or site.IsProperty():
                    sites.append(str(site.GetPrim().GetPath()
                                     if site.IsPrim()
                                     else site.GetProperty().GetPath()))
            except Exception:  # site API differences: keep the message only
                pass
        text = issue.GetErrorAsString()
        if sites:
            text += f" [at {', '.join(sites)}]"
        if kind == T.Error:
            errors.append(text)
        elif kind == T.Warn:
            warnings.append(text)
        else:
            infos.append(text)
    return len(validators), errors, warnings, infos


def get_value(attr, Usd):
    if not attr or not attr.IsValid():
        return None
    value = attr.Get()
    if value is None and attr.GetNumTimeSamples() > 0:
        value = attr.Get(Usd.TimeCode.EarliestTime())
    return value


def primvar_values(primvar, Usd):
    """Flattened primvar values (indices applied)."""
    value = primvar.ComputeFlattened()
    if value is None and primvar.GetAttr().GetNumTimeSamples() > 0:
        value = primvar.ComputeFlattened(Usd.TimeCode.EarliestTime())
    return value


def check_points_json(pts, path):
    """pts: (N, 3) float64 array of the stage's point3f values.

    The expected values are rounded to float32 first, as the exporter's
    points are stored as point3f: without that, coordinates above ~8 could
    never match within 1e-6 (a float32 ulp at 128 is 7.6e-6)."""
    try:
        with open(path, "r", encoding="utf-8") as fh:
            expected = json.load(fh)
    except (OSError, ValueError) as exc:
        return [f"cannot read --expect-points-json {path}: {exc}"]
    try:
        exp = np.asarray(expected, dtype=np.float64)
    except (TypeError, ValueError):
        exp = None
    if exp is None or not (exp.ndim == 2 and exp.shape[1] == 3 or
                           exp.size == 0 and isinstance(expected, list)):
        return [f"{path}: expected a JSON array of [x, y, z] numbers"]
    exp = exp.reshape(-1, 3)
    if len(exp) != len(pts):
        return [f"points count {len(pts)} != {len(exp)} in {path}"]
    if len(pts) == 0:
        return []
    exp32 = exp.astype(np.float32).astype(np.float64)
    diff = np.abs(pts - exp32).max(axis=1)
    diff = np.where(np.isnan(diff), np.inf, diff)
    i = int(np.argmax(diff))
    if diff[i] > POINT_TOL:
        n_bad = int(np.count_nonzero(diff > POINT_TOL))
        return [f"{n_bad} point(s) differ from {path} by more than "
                f"{POINT_TOL}: worst at index {i}: got {fmt(pts[i])}, "
                f"expected {fmt(exp[i])} (as float32: {fmt(exp32[i])}), "
                f"|diff| = {diff[i]}"]
    return []


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="USD file (.usda/.usdc/.usd)")
    ap.add_argument("--expect-curves", type=int, metavar="N",
                    help="required number of curves")
    ap.add_argument("--expect-points-json", metavar="FILE.json",
                    help="JSON array of [x,y,z]; points must match "
                         f"within {POINT_TOL} absolute")
    args = ap.parse_args(argv)

    Usd, UsdGeom, UsdValidation = import_pxr()

    if not os.path.isfile(args.file):
        fail(f"no such file: {args.file}")
    try:
        stage = Usd.Stage.Open(args.file)
    except Exception as exc:  # Tf.ErrorException on parse errors
        fail(f"cannot open stage {args.file}: {exc}")
    if stage is None:
        fail(f"cannot open stage {args.file}")

    reasons = []

    # --- UsdValidation -----------------------------------------------------
    n_validators, v_errors, v_warnings, v_infos = run_validators(
        stage, UsdValidation)
    for text in v_errors:
        eprint(f"check_usd: validation error: {text}")
    for text in v_warnings:
        eprint(f"check_usd: validation warning: {text}")
    for text in v_infos:
        eprint(f"check_usd: validation info: {text}")
    if n_validators == 0:
        reasons.append("no UsdValidation validators were loaded")
    if v_errors:
        reasons.append(f"{len(v_errors)} UsdValidation error(s) (see above)")

    # --- stage metadata ----------------------------------------------------
    if not stage.HasAuthoredMetadata("upAxis"):
        reasons.append("stage upAxis is not authored")
    elif UsdGeom.GetStageUpAxis(stage) != UsdGeom.Tokens.y:
        reasons.append(f"stage upAxis is {UsdGeom.GetStageUpAxis(stage)!r},"
                       " expected 'Y'")
    if not UsdGeom.StageHasAuthoredMetersPerUnit(stage):
        reasons.append("stage metersPerUnit is not authored")
    else:
        mpu = UsdGeom.GetStageMetersPerUnit(stage)
        if not (mpu > 0 and math.isfinite(mpu)):
            reasons.append(f"stage metersPerUnit is {mpu}, expected > 0")

    # --- the BasisCurves prim ---------------------------------------------
    curves_prims = [
        p for p in Usd.PrimRange.Stage(stage, Usd.TraverseInstanceProxies())
        if p.IsA(UsdGeom.BasisCurves)]
    if len(curves_prims) != 1:
        where = ", ".join(str(p.GetPath()) for p in curves_prims) or "none"
        fail(reasons + [f"expected exactly one BasisCurves prim, found "
                        f"{len(curves_prims)} ({where})"])
    prim = curves_prims[0]
    bc = UsdGeom.BasisCurves(prim)
    path = prim.GetPath()

    for name, attr, want in (
            ("type", bc.GetTypeAttr(), UsdGeom.Tokens.cubic),
            ("basis", bc.GetBasisAttr(), UsdGeom.Tokens.catmullRom),
            ("wrap", bc.GetWrapAttr(), UsdGeom.Tokens.pinned)):
        if not attr.HasAuthoredValue():
            reasons.append(f"{path}.{name} is not authored "
                           f"(expected {want!r})")
        elif attr.Get() != want:
            reasons.append(f"{path}.{name} is {attr.Get()!r}, "
                           f"expected {want!r}")

    counts = get_value(bc.GetCurveVertexCountsAttr(), Usd)
    points = get_value(bc.GetPointsAttr(), Usd)
    if counts is None:
        fail(reasons + [f"{path}.curveVertexCounts is not authored"])
    if points is None:
        fail(reasons + [f"{path}.points is not authored"])
    counts = list(counts)
    n_curves, n_points = len(counts), len(points)
    if n_curves == 0:
        reasons.append(f"{path} has no curves")
    bad_counts = [(i, c) for i, c in enumerate(counts) if c < 2]
    if bad_counts:
        i, c = bad_counts[0]
        reasons.append(f"{len(bad_counts)} curve(s) with fewer than 2 "
                       f"vertices (first: curve {i} has {c})")
    if sum(counts) != n_points:
        reasons.append(f"sum(curveVertexCounts) = {sum(counts)} != "
                       f"len(points) = {n_points}")
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    finite = bool(np.isfinite(pts).all())
    if not finite:
        bad = int(np.argmin(np.isfinite(pts).all(axis=1)))
        reasons.append(f"points[{bad}] is not finite: {fmt(pts[bad])}")

    # widths: one per vertex
    widths_attr = bc.GetWidthsAttr()
    widths = get_value(widths_attr, Usd)
    if widths is None:
        reasons.append(f"{path}.widths is not authored")
    else:
        interp = bc.GetWidthsInterpolation()
        if interp != UsdGeom.Tokens.vertex:
            reasons.append(f"{path}.widths interpolation is {interp!r}, "
                           "expected 'vertex'")
        if len(widths) != n_points:
            reasons.append(f"len(widths) = {len(widths)} != len(points) = "
                           f"{n_points} (vertex interpolation)")
        w = np.asarray(widths, dtype=np.float64)
        ok_w = np.isfinite(w) & (w >= 0)
        if not ok_w.all():
            neg = int(np.argmin(ok_w))
            reasons.append(f"widths[{neg}] = {w[neg]} is not a "
                           "finite value >= 0")

    # extent: must contain the points; USD's own ComputeExtent also pads by
    # half the widest width, a difference from it is only reported.
    extent = get_value(bc.GetExtentAttr(), Usd)
    if extent is not None and n_points and finite:
        if len(extent) != 2:
            reasons.append(f"{path}.extent has {len(extent)} values, "
                           "expected 2")
        else:
            lo = [float(v) for v in pts.min(axis=0)]
            hi = [float(v) for v in pts.max(axis=0)]
            if any(extent[0][k] > lo[k] + POINT_TOL or
                   extent[1][k] < hi[k] - POINT_TOL for k in range(3)):
                reasons.append(f"{path}.extent {fmt(extent[0])}.."
                               f"{fmt(extent[1])} does not contain the "
                               f"points' bounds {fmt(lo)}..{fmt(hi)}")
            elif widths is not None and len(widths) == n_points:
                usd_ext = UsdGeom.BasisCurves.ComputeExtent(points, widths)
                if usd_ext is not None and len(usd_ext) == 2 and any(
                        abs(extent[j][k] - usd_ext[j][k]) > POINT_TOL
                        for j in range(2) for k in range(3)):
                    eprint(f"check_usd: note: {path}.extent "
                           f"{fmt(extent[0])}..{fmt(extent[1])} differs "
                           "from UsdGeom.BasisCurves.ComputeExtent "
                           f"{fmt(usd_ext[0])}..{fmt(usd_ext[1])} "
                           "(points padded by half the max width)")

    # per-curve primvars
    pv_api = UsdGeom.PrimvarsAPI(prim)
    for name in ("displayColor", "st"):
        pv = pv_api.GetPrimvar(name)
        if not pv or not pv.HasAuthoredValue():
            reasons.append(f"{path}.primvars:{name} is not authored")
            continue
        interp = pv.GetInterpolation()
        if interp != UsdGeom.Tokens.uniform:
            reasons.append(f"{path}.primvars:{name} interpolation is "
                           f"{interp!r}, expected 'uniform'")
        values = primvar_values(pv, Usd)
        if values is None:
            reasons.append(f"{path}.primvars:{name} has no value "
                           "(bad indices?)")
        elif len(values) != n_curves:
            reasons.append(f"{path}.primvars:{name} has {len(values)} "
                           f"value(s), expected one per curve ({n_curves})")

    if args.expect_curves is not None and n_curves != args.expect_curves:
        reasons.append(f"curve count {n_curves} != expected "
                       f"{args.expect_curves}")
    if args.expect_points_json:
        reasons.extend(check_points_json(pts, args.expect_points_json))

    if reasons:
        fail(reasons)

    print(json.dumps({
        "ok": True,
        "curves": n_curves,
        "points": n_points,
        "validation_errors": len(v_errors),
        "validation_warnings": len(v_warnings),
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
