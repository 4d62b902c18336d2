#!/usr/bin/env python3
"""Lightcuts studies through `agglo lightcuts --json`: tree types side by side, a sweep of the
error threshold and of the light count, written as CSV and drawn with matplotlib.

Every run is one `agglo lightcuts SCENE --tree T --json` process with the common options given
after `--`; its JSON object becomes one CSV row (the tree, the threshold, the light count and
every figure the app reports). The runs of one study are interleaved (tree after tree for each
setting) so that a noisy machine hurts every tree alike.

  trees     SCENE...: each tree type once per scene (the scene table)
  threshold SCENE: each tree type at each of --thresholds (error against render time)
  lights    SCENE: each tree type at each of --counts lights (the paper's light-count study)
  build     SCENE...: the tree build time alone, medians of --repeat, of every tree at each of
            --counts lights and each of --threads (the agglomerative tree by the locally-ordered
            builder at 1 thread and the parallel one at each count), runs interleaved, a tiny
            image and no reference; a Markdown table, each cell over divisive 6D's at the same
            threads
  plot      CSV: error against render time (threshold study) or cut size, build and render
            time against the light count (lights study), one curve per tree type, as PNG
  equal-error CSV...: from a threshold study, the agglomerative tree's cut size and render time
            at each divisive point's error (log-log interpolation along the agglomerative
            curve), as ratios: the paper's comparison "at the same error", a Markdown table.
            Several CSVs (the same sweep with other --seed values: other light sets and
            representatives) are averaged per tree and threshold first

Usage: perf/lightcuts_study.py threshold SCENE --agglo build/apps/agglo --csv out.csv -- --lights 20000
       perf/lightcuts_study.py plot out.csv --out perf/images/lightcuts_threshold.png
       perf/lightcuts_study.py equal-error out.csv [seed2.csv ...]
Needs matplotlib for `plot` (Debian: python3-matplotlib).
"""

import argparse
import csv
import json
import math
import statistics
import subprocess
import sys

TREES = ["agglomerative", "divisive3d", "divisive6d", "saoh"]


def run(agglo, scene, tree, extra):
    command = [agglo, "lightcuts", scene, "--tree", tree, "--json"] + extra
    print("+ " + " ".join(command), file=sys.stderr, flush=True)
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def write_csv(path, rows):
    fields = list(rows[0].keys())
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    print("wrote %s (%d rows)" % (path, len(rows)), file=sys.stderr)


def study(args, extra):
    rows = []
    if args.study == "trees":
        for scene in args.scenes:
            for tree in TREES:
                rows.append(run(args.agglo, scene, tree, extra))
    elif args.study == "threshold":
        for threshold in args.thresholds.split(","):
            for tree in TREES:
                rows.append(run(args.agglo, args.scenes[0], tree, extra + ["--threshold", threshold]))
    else:
        for count in args.counts.split(","):
            for tree in TREES:
                rows.append(run(args.agglo, args.scenes[0], tree, extra + ["--lights", count]))
    write_csv(args.csv, rows)


def build_times(args, extra):
    """The tree build times of the build study, as CSV rows and a Markdown table."""
    tiny = ["--width", "8", "--height", "8", "--reference-pixels", "0"]
    threads = [int(t) for t in args.threads.split(",")]
    columns = [("agglomerative", "local", 1)] + [("agglomerative", "parallel", t) for t in threads]
    columns += [(tree, None, t) for tree in TREES[1:] for t in threads]
    rows, times = [], {}
    for scene in args.scenes:
        for count in args.counts.split(","):
            for _ in range(args.repeat):
                for tree, builder, t in columns:
                    options = extra + tiny + ["--lights", count, "--threads", str(t)]
                    if builder:
                        options += ["--builder", builder]
                    row = run(args.agglo, scene, tree, options)
                    row.update({"tree": tree, "builder": builder or "", "threads": t, "lights": count})
                    rows.append(row)
                    times.setdefault((scene, count, tree, builder, t), []).append(float(row["tree_build_seconds"]))
    write_csv(args.csv, rows)
    median = lambda key: statistics.median(times[key])
    names = ["%s %s %dT" % (tree, builder, t) if builder else "%s %dT" % (tree, t) for tree, builder, t in columns]
    print("| scene | lights | " + " | ".join(names) + " |")
    print("|---|---:|" + "---:|" * len(columns))
    for scene in args.scenes:
        for count in args.counts.split(","):
            cells = []
            for tree, builder, t in columns:
                seconds, six = median((scene, count, tree, builder, t)), median((scene, count, "divisive6d", None, t))
                cells.append("%.4f (%.1fx)" % (seconds, seconds / six))
            print("| %s | %s | %s |" % (scene.split("/")[-1], count, " | ".join(cells)))


def plot(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(args.scenes[0]) as f:
        rows = list(csv.DictReader(f))
    by_tree = {}
    for row in rows:
        by_tree.setdefault(row["tree"], []).append(row)
    varying = "lights" if len({r["lights"] for r in rows}) > 1 else "threshold"
    if varying == "threshold":
        fig, ax = plt.subplots(figsize=(6, 4.2))
        for tree, points in by_tree.items():
            points.sort(key=lambda r: float(r["render_seconds"]))
            ax.plot([float(r["render_seconds"]) for r in points], [100 * float(r["relative_error_mean"]) for r in points],
                    marker="o", label=tree)
            for r in points:
                at = (float(r["render_seconds"]), 100 * float(r["relative_error_mean"]))
                ax.annotate("%g" % round(float(r["threshold"]), 4), at, fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xlabel("render time (s)")
        ax.set_ylabel("mean relative error against every light (%)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title("%s, %s lights: error threshold sweep" % (rows[0]["scene"].split("/")[-1], rows[0]["lights"]))
    else:
        fig, axes = plt.subplots(1, 3, figsize=(13, 4))
        for tree, points in by_tree.items():
            points.sort(key=lambda r: int(r["lights"]))
            n = [int(r["lights"]) for r in points]
            axes[0].plot(n, [float(r["avg_cut_size"]) for r in points], marker="o", label=tree)
            axes[1].plot(n, [float(r["tree_build_seconds"]) for r in points], marker="o", label=tree)
            axes[2].plot(n, [float(r["render_seconds"]) for r in points], marker="o", label=tree)
        for ax, label in zip(axes, ["average cut size", "tree build time (s)", "render time (s)"]):
            ax.set_xlabel("lights")
            ax.set_ylabel(label)
            ax.set_xscale("log")
        axes[1].set_yscale("log")
        fig.suptitle("%s: light count study" % rows[0]["scene"].split("/")[-1])
    for ax in fig.axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("wrote " + args.out, file=sys.stderr)


def along(points, error, field):
    """`field` of the curve `points` (sorted by error) at `error`, interpolated in log-log
    between the two points around it; None outside the curve."""
    for lo, hi in zip(points, points[1:]):
        e0, e1 = float(lo["relative_error_mean"]), float(hi["relative_error_mean"])
        if e0 <= error <= e1 and e0 > 0 and e1 > e0:
            t = (math.log(error) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp((1 - t) * math.log(float(lo[field])) + t * math.log(float(hi[field])))
    return None


def averaged(paths):
    """The rows of every CSV, averaged per (tree, threshold) over the files."""
    groups = {}
    for path in paths:
        with open(path) as f:
            for row in csv.DictReader(f):
                groups.setdefault((row["tree"], row["threshold"]), []).append(row)
    rows = []
    for (tree, threshold), group in groups.items():
        row = {"tree": tree, "threshold": threshold}
        for field in ("relative_error_mean", "avg_cut_size", "render_seconds"):
            row[field] = sum(float(r[field]) for r in group) / len(group)
        rows.append(row)
    return rows


def equal_error(args):
    rows = averaged(args.scenes)
    by_tree = {}
    for row in rows:
        by_tree.setdefault(row["tree"], []).append(row)
    # Errors are noisy at a few hundred pixels: the curve is the points in error order, and a
    # non-monotone stretch only narrows where it is interpolated.
    agglomerative = sorted(by_tree.pop("agglomerative"), key=lambda r: float(r["relative_error_mean"]))
    print("| tree | threshold | its error | its cut | agglomerative cut at that error | cut ratio "
          "| its render (s) | agglomerative render at that error (s) | render ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for tree, points in sorted(by_tree.items()):
        for r in sorted(points, key=lambda r: float(r["threshold"])):
            error, cut, render = float(r["relative_error_mean"]), float(r["avg_cut_size"]), float(r["render_seconds"])
            agg_cut, agg_render = along(agglomerative, error, "avg_cut_size"), along(agglomerative, error, "render_seconds")
            if agg_cut is None:
                print("| %s | %g | %.2f%% | %.1f | outside the agglomerative curve | | %.2f | | |"
                      % (tree, float(r["threshold"]), 100 * error, cut, render))
                continue
            print("| %s | %g | %.2f%% | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f |"
                  % (tree, float(r["threshold"]), 100 * error, cut, agg_cut, agg_cut / cut, render, agg_render,
                     agg_render / render))


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=["trees", "threshold", "lights", "build", "plot", "equal-error"])
    parser.add_argument("scenes", nargs="+", help="scene specs (a CSV file for plot)")
    parser.add_argument("--agglo", default="build/apps/agglo")
    parser.add_argument("--csv", default="lightcuts.csv")
    parser.add_argument("--thresholds", default="0.005,0.01,0.02,0.04,0.08")
    parser.add_argument("--counts", default="10000,25000,50000,100000,200000")
    parser.add_argument("--out", default="lightcuts.png")
    parser.add_argument("--threads", default="1,2", help="build: arena sizes")
    parser.add_argument("--repeat", type=int, default=3, help="build: runs per cell")
    args = parser.parse_args(argv)
    if args.study == "build":
        build_times(args, extra)
    elif args.study == "plot":
        plot(args)
    elif args.study == "equal-error":
        equal_error(args)
    else:
        study(args, extra)


if __name__ == "__main__":
    main()
