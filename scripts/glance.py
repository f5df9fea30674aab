#!/usr/bin/env python3
"""Prints the at-a-glance table of docs/results.md from the experiment reports (<name>.json) in a results folder.

    python3 scripts/glance.py DIR

Every number comes from DIR's JSON files, so the table cannot drift from the run it summarises; an experiment
without its JSON file is left out. 95 % intervals are the reports' own (bootstraps over articles) or, for
outcomes independent by construction (piles, episodes), the reports' Wilson intervals.
"""
import json
import math
import os
import sys


def get(j, *path):
    for p in path:
        if not isinstance(j, dict) or p not in j:
            return None
        j = j[p]
    return j


def pct(x, interval=None, d=1):
    if x is None:
        return "—"
    s = f"{100 * x:.{d}f} %"
    if interval and None not in interval and not any(math.isnan(v) for v in interval):
        s += f" [{100 * interval[0]:.{d}f}–{100 * interval[1]:.{d}f}]"
    return s


def num(x, interval=None, d=0):
    if x is None:
        return "—"
    s = f"{x:.{d}f}"
    if interval:
        s += f" [{interval[0]:.{d}f}–{interval[1]:.{d}f}]"
    return s


def isolation_rows(r):
    d, g = get(r, "variants", "diss"), get(r, "variants", "guarded")
    if not d or not g:
        return []
    piles, items = d["piles"], d["items"]

    def cleared(v):
        s = f"{v['piles_cleared']} / {v['piles']}"
        iv = v.get("piles_cleared_interval_95")
        return s + (f" [{100 * iv[0]:.0f}–{100 * iv[1]:.0f} %]" if iv else "")

    def attempts(v):
        return f"{v['attempts_mean']:.2f} (max {v['attempts_max']})"

    label = f"isolation ({piles} piles, {items} items)"
    return [(label, "bobbing attempts per extracted item", '"no more than two"', attempts(d), attempts(g) + " (guarded)"),
            ("isolation", "piles cleared", "all", cleared(d), cleared(g)),
            ("isolation", "stereo bad pixels (> 1 px), density", "—",
             f"{pct(d['stereo_bad_pixel_rate'])}, {pct(d['stereo_density'], d=0)}",
             f"{pct(g['stereo_bad_pixel_rate'])}, {pct(g['stereo_density'], d=0)}")]


def hanging_rows(r):
    iv = r.get("combo_a_interval_95", {})
    views = get(r, "silhouette_iou", "views")
    single = get(r, "diss", "combo_a_single_view_mean")
    multi = get(r, "diss", "combo_a_multi_view_mean")
    test = get(r, "presets", "default")
    if test:  # the defaults' test, with its intervals
        div = r.get("default_interval_95", {})
        name = " (" + test.replace("_", " ").capitalize() + ", the defaults)"
        ours_disjoint = pct(get(r, "article_disjoint_loo", test, "mean"), div.get("article_disjoint_loo")) + name
        ours_multi = pct(get(r, "multi_view", test, "mean"), div.get("multi_view")) + name
        trained = r.get("shape_svm_trained")
        if trained:  # the defaults trained on a separate set of other articles
            name = f" (Shape svm trained on {trained['train_articles']} other articles, the defaults)"
            ours_disjoint = pct(get(trained, "single_view", "mean"), trained.get("single_view_interval_95")) + name
            ours_multi = (pct(get(trained, "multi_view", "mean"), trained.get("multi_view_interval_95")) + "; 5 views "
                          + pct(get(trained, "multi_view_5_views", "mean"),
                                trained.get("multi_view_5_views_interval_95")) + name)
    else:  # a report from before the presets
        ours = get(r, "beyond_diss", "distance_normalised") or {}
        ours_disjoint = pct(get(ours, "article_disjoint_loo", "combo_b", "mean")) + " (Combo B, rescaled)"
        ours_multi = pct(get(ours, "multi_view", "combo_b", "mean")) + " (Combo B, rescaled)"
    return [(f"hanging ({views} views)", "Combo A, single view, leave-one-out", pct(single),
             pct(get(r, "image_loo", "combo_a", "mean"), iv.get("image_loo")), "—"),
            ("hanging", "single view, article-disjoint", "—",
             pct(get(r, "article_disjoint_loo", "combo_a", "mean"), iv.get("article_disjoint_loo")), ours_disjoint),
            ("hanging", "multi-view", pct(multi), pct(get(r, "multi_view", "combo_a", "mean"), iv.get("multi_view")),
             ours_multi)]


def lying_rows(r):
    a, n = get(r, "dataset", "articles"), get(r, "dataset", "instances")
    iv = r.get("mean_tpr_interval_95", {})

    def cell(summary, method):
        return pct(get(r, summary, method, "7", "local+global"), get(iv, method, "7", "local+global"))

    label = f"lying ({a} articles, {n} instances)"
    key = "outline_svm_trained" if "outline_svm_trained" in r else "outline_svm"
    outline = pct(get(r, key, "summary", "7"), get(r, key, "mean_tpr_interval_95", "7"))
    if key == "outline_svm_trained":
        outline += " (+ training set of other articles)"
    detectors = pct(get(r, "characteristic_rates", "mean_balanced_accuracy", "*")) + " (*)"
    if "outline detectors" in (get(r, "characteristic_rates", "mean_balanced_accuracy") or {}):
        detectors += "; " + pct(get(r, "characteristic_rates", "mean_balanced_accuracy", "outline detectors")) + \
            " (outline detectors)"
    return [(label, "L-C-S-H, 7 categories, local+global", pct(get(r, "diss_summary", "L-C-S-H", "7", "local+global")),
             cell("summary", "L-C-S-H"), cell("improved_summary", "L-C-S-H*") + " (L-C-S-H*)"),
            ("lying", "baseline SVM, 7 categories, local+global",
             pct(get(r, "diss_summary", "baseline", "7", "local+global")), cell("summary", "baseline"),
             cell("improved_summary", "baseline*") + " (baseline*)"),
            ("lying", "outline SVM (not in [Diss]), 7 categories", "—", "—", outline),
            ("lying", "characteristic SVMs, mean balanced accuracy", "—",
             pct(get(r, "characteristic_rates", "mean_balanced_accuracy", "[Diss]")), detectors)]


def unfolding_rows(r):
    eps = r.get("episodes", [])
    if not eps:
        return []
    per_type = {}
    for e in eps:
        per_type[e["type"]] = per_type.get(e["type"], 0) + 1
    d, ours = get(r, "diss", "folded_phase1"), get(r, "phase1", "folded")
    k = r["episodes_reaching_95"]
    label = f"unfolding ({len(eps)} episodes: " + ", ".join(f"{v} {t}" for t, v in sorted(per_type.items())) + ")"
    arrow = lambda p: "—" if not p else f"{pct(p['initial'])} → {pct(p['final'])}"
    flap = get(r, "pooled", "flap")  # the flap planner (ours) on the same starts, when the report has it

    def reached(j):
        return f"{j['episodes_reaching_95']} / {j['episodes']} {pct(j['success_rate_95'], j.get('success_rate_95_interval_95'))}"

    def pulls(x):
        return "—" if x is None else f"{x:.0f}"

    return [(label, "folded start: PC_flat after phase 1", arrow(d), arrow(ours), "—"),
            ("unfolding", "episodes reaching 95 % flat", "(one run: 95.6 % in 49 pulls)",
             f"{k} / {len(eps)} {pct(r['success_rate_95'], r.get('success_rate_95_interval_95'))}",
             reached(flap) + " (flap planner)" if flap else "—"),
            ("unfolding", "median pulls to 95 % flat", "49", pulls(r.get("median_pulls_to_95")),
             pulls(flap.get("median_pulls_to_95")) if flap else "—"),
            ("unfolding", "median final PC_flat", "—", pct(r.get("median_final_pc_flat")),
             pct(flap.get("median_final_pc_flat")) if flap else "—")]


def pose_rows(r):
    t = r.get("table_5_1", {})
    diss, ours = t.get("S+D+C+B [Diss]", {}), t.get("S+D+C+B", {})
    default_run = get(r, "presets", "default") or "S+D+C+B flow rigid"  # `clothsense track`'s defaults
    best = t.get(default_run, {})
    if not ours:
        return []

    def mse(row):
        return num(row.get("mse_all_px2"), row.get("mse_all_px2_interval_95"))

    def rmse(row):
        return num(row.get("rmse_3d_mm"), row.get("rmse_3d_mm_interval_95"), 1)

    g = get(r, "regrasp")
    reg = lambda run: num(get(g, run, "textured", "mse_all_px2"))
    articles = ours.get("articles", "?")
    tag = f" ({default_run}, the defaults)"
    return [(f"pose (Table 5.1: {articles} shirts)", "S+D+C+B, MSE all vertices [px²]",
             f"{get(r, 'diss', 'S+D+C+B', 'mse_all_px2')}", mse(diss),
             f"{mse(best)}{tag}; {mse(ours)} matched features"),
            ("pose", "S+D+C+B, per-vertex 3-D RMSE [mm]", "—", rmse(diss), f"{rmse(best)}{tag}; {rmse(ours)} matched features"),
            ("pose", "S+D+C+B, MSE to the true surface [px²]", "—", num(diss.get("mse_surface_px2"), d=1),
             num(best.get("mse_surface_px2"), d=1) + tag),
            ("pose", "viewed vertices", f"{get(r, 'diss', 'S+D+C+B', 'viewed_pct')} %",
             f"{diss.get('viewed_pct', 0):.1f} %", f"{best.get('viewed_pct', 0):.1f} %"),
            ("pose", "release and regrasp, MSE all, textured [px²]", "—", reg("S+D+C+B [Diss]"),
             f"{reg(default_run)}{tag}; {reg('S+D+C+B')} matched features")]


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(sys.argv) == 2 else 2
    folder = sys.argv[1]
    builders = {"isolation": isolation_rows, "hanging": hanging_rows, "lying": lying_rows,
                "unfolding": unfolding_rows, "pose": pose_rows}
    rows = []
    for name, build in builders.items():
        path = os.path.join(folder, name + ".json")
        if not os.path.exists(path):
            continue
        try:
            with open(path) as f:
                rows += build(json.load(f)["results"])
        except (ValueError, KeyError, TypeError) as e:
            print(f"glance.py: {path}: unreadable report ({e})", file=sys.stderr)
            return 1
    print("| experiment | measure | [Diss] | [Diss]'s method here | our variant here |")
    print("| :--- | :--- | ---: | ---: | ---: |")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
