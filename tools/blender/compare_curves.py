"""Compare two curves dumps (make_groom.py's expected.json, read_usd_curves.py's output).

In:  A.json B.json [--tol T (default 1e-5)] [--ignore-radii]
     Each file holds {"objects": [...]} as curves_json.py writes; objects are
     paired in order and must be as many in both.
Out: stdout JSON {"ok", "objects": [{"a", "b", "curves", "points",
     "max_position_diff", "max_radius_diff", "problems"}], "worst"}.
Exits 0 when counts and per-curve counts match and every position and radius
is within T (absolute); 1 otherwise, with the worst difference on stderr.
Plain Python: any python3 runs it.
"""

import argparse
import json
import sys


def max_diff(a, b):
    """(largest |a - b| over nested number lists, flat index of it)."""
    worst, at = 0.0, None
    for i, (x, y) in enumerate(zip(a, b)):
        x, y = (x, y) if isinstance(x, list) else ([x], [y])
        d = max(abs(p - q) for p, q in zip(x, y))
        if d > worst:
            worst, at = d, i
    return worst, at


def compare(a, b, tol, ignore_radii):
    out = {"a": a["name"], "b": b["name"], "curves": [a["curve_count"], b["curve_count"]],
           "points": [a["point_count"], b["point_count"]], "max_position_diff": None,
           "max_radius_diff": None, "problems": []}
    problems = out["problems"]
    if a["points_per_curve"] != b["points_per_curve"]:
        problems.append("curve or per-curve point counts differ")
        return out
    d, at = max_diff(a["positions"], b["positions"])
    out["max_position_diff"] = d
    if d > tol:
        problems.append(f"position {at} differs by {d:.3g}: "
                        f"{a['positions'][at]} vs {b['positions'][at]}")
    if not ignore_radii:
        if (a["radii"] is None) != (b["radii"] is None):
            problems.append("radii present in one file only")
        elif a["radii"] is not None:
            d, at = max_diff(a["radii"], b["radii"])
            out["max_radius_diff"] = d
            if d > tol:
                problems.append(f"radius {at} differs by {d:.3g}: "
                                f"{a['radii'][at]} vs {b['radii'][at]}")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--tol", type=float, default=1e-5)
    ap.add_argument("--ignore-radii", action="store_true")
    args = ap.parse_args()
    try:
        docs = [json.load(open(p)) for p in (args.a, args.b)]
        objs = [d["objects"] for d in docs]
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"compare_curves: error: cannot read the inputs: {e}")
    if len(objs[0]) != len(objs[1]) or not objs[0]:
        sys.exit(f"compare_curves: error: {len(objs[0])} vs {len(objs[1])} curves objects")

    results = [compare(a, b, args.tol, args.ignore_radii) for a, b in zip(*objs)]
    problems = [p for r in results for p in r["problems"]]
    worst = max((r[k] or 0.0 for r in results for k in ("max_position_diff", "max_radius_diff")),
                default=0.0)
    print(json.dumps({"ok": not problems, "tol": args.tol, "worst": worst, "objects": results},
                     indent=1))
    if problems:
        for p in problems:
            print(f"compare_curves: {p}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
